#include "mgso/camera/undistorter.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mgso/util/error.h"

namespace mgso {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

Camera EurocCamera() {
  const std::vector<double> p = {458.654,     457.296,    367.215,    248.375,
                                 -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  return {*MakeCameraModel("RadTan", p), 752, 480};
}
Camera FisheyeCamera() {
  const std::vector<double> p = {190.978,      190.973,       254.932,       256.897,
                                 0.0034823894, 0.00071509686, -0.0020532361, 0.00020293673};
  return {*MakeCameraModel("EquiDistant", p), 512, 512};
}
Camera FovCamera() {
  const std::vector<double> p = {0.5357 * 640, 0.6696 * 512, 0.4932 * 640 - 0.5, 0.5004 * 512 - 0.5,
                                 0.897966};
  return {*MakeCameraModel("FOV", p), 640, 512};
}
Camera PinholeInput() {
  return {*MakeCameraModel("Pinhole", std::vector<double>{500.0, 505.0, 319.5, 241.0}), 640, 480};
}

int CountInvalid(const ImageU8& mask, int border) {
  int invalid = 0;
  for (int y = border; y < mask.height() - border; ++y) {
    for (int x = border; x < mask.width() - border; ++x) invalid += mask(x, y) != 255;
  }
  return invalid;
}

// A smooth pattern on the normalized undistorted plane (wavelengths of ~40-60 output pixels).
float Scene(double x, double y) {
  return static_cast<float>(100.0 + 60.0 * std::sin(9.0 * x + 1.0) * std::cos(7.0 * y - 0.5) +
                            20.0 * x);
}

// The distorted image the input camera takes of Scene.
ImageF RenderInput(const Camera& camera) {
  ImageF image(camera.width, camera.height);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      Vector3d ray;
      EXPECT_TRUE(Unproject(camera, Vector2d(u, v), &ray));
      image(u, v) = Scene(ray.x(), ray.y());
    }
  }
  return image;
}

void ExpectCropIsValidAndTight(const Camera& input, int out_width, int out_height) {
  const Undistorter undistorter(input, UndistortSpec::Crop(out_width, out_height));
  const PinholeCamera& out = undistorter.output();
  EXPECT_EQ(out.width, out_width);
  EXPECT_EQ(out.height, out_height);
  EXPECT_NO_THROW(out.Validate());
  // Every output pixel samples inside the input.
  EXPECT_EQ(CountInvalid(undistorter.valid_mask(), 0), 0) << ModelName(input);
  // Tight: widening the field of view by 2% on every side leaves the input somewhere.
  const double factor = 1.02;
  const double cx = (out.cx + 0.5 * (factor - 1.0) * (out_width - 1.0)) / factor;
  const double cy = (out.cy + 0.5 * (factor - 1.0) * (out_height - 1.0)) / factor;
  const Undistorter wider(input, UndistortSpec::Intrinsics(out_width, out_height, out.fx / factor,
                                                           out.fy / factor, cx, cy));
  EXPECT_GT(CountInvalid(wider.valid_mask(), 0), 0) << ModelName(input);
}

TEST(Undistorter, CropContainsOnlyValidPixelsAndIsTight) {
  ExpectCropIsValidAndTight(EurocCamera(), 752, 480);
  ExpectCropIsValidAndTight(EurocCamera(), 640, 480);
  ExpectCropIsValidAndTight(FisheyeCamera(), 512, 512);
  ExpectCropIsValidAndTight(FovCamera(), 640, 480);
}

TEST(Undistorter, CropOfBarrelDistortionWidensTheView) {
  // Barrel distortion (k1 < 0) compresses the periphery, so undistorted, the input's edge
  // midpoints lie further out than in the distorted image (EuRoC: x = -1.02 for xd = -0.80)
  // and the crop at the input size needs a shorter focal length.
  const Undistorter undistorter(EurocCamera(), UndistortSpec::Crop(752, 480));
  EXPECT_LT(undistorter.output().fx, 0.85 * 458.654);
  EXPECT_LT(undistorter.output().fy, 0.95 * 457.296);
  EXPECT_FALSE(undistorter.is_identity());
}

TEST(Undistorter, CropCornerRules) {
  // TUM RGB-D fr1 with OpenCV's k3: the valid undistorted region is barrel-shaped, so the
  // rectangle through the centre-line extents fails at its corners first.
  const Camera input{
      *MakeCameraModel("RadTan", std::vector<double>{517.3, 516.5, 318.6, 255.3, 0.2624, -0.9531,
                                                     -0.0054, 0.0026, 1.1633}),
      640, 480};
  const Undistorter dso(input, UndistortSpec::Crop(640, 480));
  Undistorter::Options options;
  options.crop_corner_rule = Undistorter::Options::CropCornerRule::kBoth;
  const Undistorter both(input, UndistortSpec::Crop(640, 480), options);
  EXPECT_EQ(CountInvalid(dso.valid_mask(), 0), 0);
  EXPECT_EQ(CountInvalid(both.valid_mask(), 0), 0);
  // DSO's rule keeps the full vertical extent and pays with the horizontal one.
  EXPECT_LT(dso.output().fy, both.output().fy);
  EXPECT_GT(dso.output().fx / dso.output().fy, 1.25);
  EXPECT_NEAR(both.output().fx / both.output().fy, 1.0, 0.02);
  // Field of view (area of the rectangle in the normalized plane ∝ 1 / (fx fy)).
  EXPECT_GT(dso.output().fx * dso.output().fy, 1.2 * both.output().fx * both.output().fy);
  // Where corners never fail, the rules agree.
  const Undistorter euroc_dso(EurocCamera(), UndistortSpec::Crop(752, 480));
  const Undistorter euroc_both(EurocCamera(), UndistortSpec::Crop(752, 480), options);
  EXPECT_EQ(euroc_dso.output(), euroc_both.output());
}

TEST(Undistorter, RemapRecoversTheUndistortedImage) {
  for (const Camera& input : {EurocCamera(), FovCamera()}) {
    const Undistorter undistorter(input, UndistortSpec::Crop(input.width, input.height));
    const ImageF distorted = RenderInput(input);
    const ImageF undistorted = undistorter.Undistort(distorted);
    const PinholeCamera& out = undistorter.output();
    ASSERT_TRUE(undistorted.SameSize(out.width, out.height));
    double sum_error = 0.0;
    double max_error = 0.0;
    for (int v = 0; v < out.height; ++v) {
      for (int u = 0; u < out.width; ++u) {
        const Vector3d ray = out.Unproject(Vector2d(u, v));
        const double error = std::abs(undistorted(u, v) - Scene(ray.x(), ray.y()));
        sum_error += error;
        max_error = std::max(max_error, error);
      }
    }
    // Only bilinear interpolation error of a ±60 pattern remains; a wrong mapping gives tens.
    EXPECT_LT(sum_error / out.width / out.height, 0.1) << ModelName(input);
    EXPECT_LT(max_error, 0.6) << ModelName(input);
  }
}

TEST(Undistorter, InputPixelSeesTheOutputRay) {
  const Undistorter undistorter(EurocCamera(), UndistortSpec::Crop(640, 480));
  for (const Vector2d& output_pixel : {Vector2d(0, 0), Vector2d(639, 479), Vector2d(100.5, 7)}) {
    Vector2d input_pixel;
    ASSERT_TRUE(undistorter.InputPixel(output_pixel, &input_pixel));
    Vector3d ray;
    ASSERT_TRUE(Unproject(undistorter.input(), input_pixel, &ray));
    EXPECT_LT((undistorter.output().Project(ray) - output_pixel).norm(), 1e-6);
    Vector2d back;
    ASSERT_TRUE(undistorter.OutputPixel(input_pixel, &back));
    EXPECT_LT((back - output_pixel).norm(), 1e-6);
  }
}

TEST(Undistorter, AllImageTypesAgree) {
  const Camera input = EurocCamera();
  const Undistorter undistorter(input, UndistortSpec::Crop(640, 480));
  const ImageF scene = RenderInput(input);
  ImageU8 gray(input.width, input.height);
  ImageRgb8 rgb(input.width, input.height);
  ImageRgbF rgbf(input.width, input.height);
  for (int v = 0; v < input.height; ++v) {
    for (int u = 0; u < input.width; ++u) {
      const float value = std::clamp(scene(u, v), 0.0f, 255.0f);
      gray(u, v) = static_cast<std::uint8_t>(value);
      for (int c = 0; c < 3; ++c) {
        rgb(u, v, c) = static_cast<std::uint8_t>(c == 1 ? 255 - gray(u, v) : gray(u, v));
        rgbf(u, v, c) = static_cast<float>(rgb(u, v, c));
      }
    }
  }
  ImageF gray_f(input.width, input.height);
  for (std::size_t i = 0; i < gray.num_values(); ++i) gray_f.data()[i] = gray.data()[i];

  const ImageU8 out_gray = undistorter.Undistort(gray);
  const ImageF out_gray_f = undistorter.Undistort(gray_f);
  const ImageRgb8 out_rgb = undistorter.Undistort(rgb);
  const ImageRgbF out_rgbf = undistorter.Undistort(rgbf);
  float worst_rounding = 0.0f;
  float worst_float_rgb = 0.0f;
  int rgb_mismatches = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const float expected = out_gray_f(u, v);
      worst_rounding = std::max(worst_rounding, std::abs(out_gray(u, v) - expected));
      rgb_mismatches += out_rgb(u, v, 0) != out_gray(u, v) || out_rgb(u, v, 2) != out_gray(u, v);
      worst_float_rgb =
          std::max({worst_float_rgb, std::abs(out_rgbf(u, v, 1) - (255.0f - expected)),
                    std::abs(out_rgbf(u, v, 0) - expected)});
    }
  }
  EXPECT_LE(worst_rounding, 0.5f + 1e-3f);  // 8-bit output is the float output rounded.
  EXPECT_EQ(rgb_mismatches, 0);
  EXPECT_LT(worst_float_rgb, 1e-3f);
}

TEST(Undistorter, PixelsOutsideTheInputAreZero) {
  // A much wider output than the input sees: its periphery has no source.
  const Camera input = EurocCamera();
  const Undistorter undistorter(input,
                                UndistortSpec::Intrinsics(752, 480, 200.0, 200.0, 375.5, 239.5));
  ImageF image(752, 480, 7.0f);
  const ImageF out = undistorter.Undistort(image);
  int zero = 0;
  int seven = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 752; ++u) {
      const bool valid = undistorter.valid_mask()(u, v) == 255;
      EXPECT_NEAR(out(u, v), valid ? 7.0f : 0.0f, 1e-5f);
      zero += !valid;
      seven += valid;
    }
  }
  EXPECT_GT(zero, 10000);
  EXPECT_GT(seven, 10000);
  EXPECT_EQ(undistorter.valid_mask()(0, 0), 0);
  EXPECT_EQ(undistorter.valid_mask()(375, 239), 255);
}

TEST(Undistorter, ExplicitIntrinsics) {
  const Undistorter undistorter(EurocCamera(),
                                UndistortSpec::Intrinsics(640, 400, 400.0, 401.0, 320.0, 200.5));
  EXPECT_EQ(undistorter.output(), (PinholeCamera{640, 400, 400.0, 401.0, 320.0, 200.5}));
  // The optical axis lands on both principal points.
  Vector2d input_pixel;
  ASSERT_TRUE(undistorter.InputPixel(Vector2d(320.0, 200.5), &input_pixel));
  EXPECT_NEAR(input_pixel.x(), 367.215, 1e-9);
  EXPECT_NEAR(input_pixel.y(), 248.375, 1e-9);
  EXPECT_THROW(Undistorter(EurocCamera(), UndistortSpec::Intrinsics(640, 400, -1, 1, 0, 0)),
               InputError);
}

TEST(Undistorter, NoneKeepsTheInputIntrinsics) {
  const Undistorter undistorter(EurocCamera(), UndistortSpec::None(752, 480));
  EXPECT_EQ(undistorter.output(), (PinholeCamera{752, 480, 458.654, 457.296, 367.215, 248.375}));
  EXPECT_FALSE(undistorter.is_identity());
  // Undistorting with the same K moves the periphery but not the principal point.
  Vector2d input_pixel;
  ASSERT_TRUE(undistorter.InputPixel(Vector2d(367.215, 248.375), &input_pixel));
  EXPECT_NEAR((input_pixel - Vector2d(367.215, 248.375)).norm(), 0.0, 1e-9);

  try {
    const Undistorter undistorter_none(EurocCamera(), UndistortSpec::None(640, 480), {},
                                       "calib.txt");
    FAIL() << "'none' with another size must throw";
  } catch (const InputError& error) {
    EXPECT_EQ(error.source(), "calib.txt");
    EXPECT_NE(std::string(error.what()).find("752x480"), std::string::npos) << error.what();
  }
}

TEST(Undistorter, PinholeInputPassesThrough) {
  const Camera input = PinholeInput();
  ImageU8 image(640, 480);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) image(u, v) = static_cast<std::uint8_t>((u * 7 + v * 13) % 256);
  }
  for (const UndistortSpec& spec : {UndistortSpec::None(640, 480), UndistortSpec::Crop(640, 480),
                                    UndistortSpec::Intrinsics(640, 480, 500, 505, 319.5, 241)}) {
    const Undistorter undistorter(input, spec);
    EXPECT_TRUE(undistorter.is_identity());
    EXPECT_EQ(undistorter.output(), (PinholeCamera{640, 480, 500.0, 505.0, 319.5, 241.0}));
    const ImageU8 out = undistorter.Undistort(image);
    ASSERT_TRUE(out.SameSize(image));
    EXPECT_TRUE(std::equal(out.data(), out.data() + out.num_values(), image.data()));
    EXPECT_EQ(CountInvalid(undistorter.valid_mask(), 0), 0);
  }
  // Cropping a pinhole to another size only rescales it.
  const Undistorter half(input, UndistortSpec::Crop(320, 240));
  EXPECT_FALSE(half.is_identity());
  EXPECT_NEAR(half.output().fx, 500.0 * 319.0 / 639.0, 1e-6);
  EXPECT_NEAR(half.output().cx, 319.5 * 319.0 / 639.0, 1e-6);
  EXPECT_EQ(CountInvalid(half.valid_mask(), 0), 0);
}

TEST(Undistorter, RejectsBadInput) {
  const Undistorter undistorter(EurocCamera(), UndistortSpec::Crop(640, 480));
  EXPECT_THROW(undistorter.Undistort(ImageU8(640, 480)), InputError);
  // Crop needs the principal point inside the image.
  const Camera off_centre{*MakeCameraModel("RadTan", std::vector<double>{458.0, 457.0, 800.0, 248.0,
                                                                         -0.28, 0.07, 0.0, 0.0}),
                          752, 480};
  EXPECT_THROW(Undistorter(off_centre, UndistortSpec::Crop(640, 480)), InputError);
  EXPECT_THROW(Undistorter(EurocCamera(), UndistortSpec::Crop(0, 480)), InputError);
  EXPECT_THROW(Undistorter(EurocCamera(), UndistortSpec::Crop(1, 480)), InputError);
  Camera bad_focal = PinholeInput();
  bad_focal.model = *MakeCameraModel("Pinhole", std::vector<double>{-500.0, 505.0, 319.5, 241.0});
  EXPECT_THROW(Undistorter(bad_focal, UndistortSpec::Crop(640, 480)), InputError);
}

}  // namespace
}  // namespace mgso
