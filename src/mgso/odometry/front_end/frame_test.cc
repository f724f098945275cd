#include "mgso/odometry/front_end/frame.h"

#include <gtest/gtest.h>

#include "mgso/odometry/front_end/frame_preparer.h"

namespace mgso::odometry {
namespace {

PinholeCamera TestCamera(int w, int h) {
  return {w, h, 0.8 * w, 0.8 * w, (w - 1) / 2.0, (h - 1) / 2.0};
}

TEST(FramePyramid, LevelsCamerasAndGradients) {
  const PinholeCamera camera = TestCamera(640, 480);
  ImageF ramp(640, 480);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) ramp(x, y) = 0.25f * x + 0.1f * y;
  const FramePyramid pyramid = BuildFramePyramid(ramp, camera);
  ASSERT_EQ(pyramid.num_levels(), 4);  // DSO's rule: 80×60 coarsest
  EXPECT_EQ(pyramid.width(3), 80);
  EXPECT_EQ(pyramid.height(3), 60);
  for (int l = 0; l < 4; ++l) {
    EXPECT_EQ(pyramid.cameras[l], camera.AtPyramidLevel(l));
    // The ramp's slope doubles per level (pixels twice as large).
    const float scale = static_cast<float>(1 << l);
    EXPECT_NEAR(pyramid.images[l](20, 20, 1), 0.25f * scale, 1e-4);
    EXPECT_NEAR(pyramid.images[l](20, 20, 2), 0.1f * scale, 1e-4);
    EXPECT_NEAR(pyramid.squared_gradients[l](20, 20), scale * scale * (0.25f * 0.25f + 0.1f * 0.1f),
                1e-4);
  }
}

TEST(FramePyramid, GradientWeightScalesSquaredGradient) {
  const PinholeCamera camera = TestCamera(64, 48);
  ImageF ramp(64, 48);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) ramp(x, y) = 100.0f + x;
  const std::vector<float> weight(256, 0.5f);
  const FramePyramid pyramid = BuildFramePyramid(ramp, camera, 1, &weight);
  EXPECT_NEAR(pyramid.squared_gradients[0](10, 10), 0.25f, 1e-5);  // (1 · 0.5)²
}

TEST(FramePreparer, IdentityCalibrationKeepsImages) {
  io::SequenceInfo info;
  info.calibration.input.model =
      PinholeModel<double>(PinholeModel<double>::ParamsVector(50, 50, 15.5, 11.5));
  info.calibration.input.width = 32;
  info.calibration.input.height = 24;
  info.calibration.output = UndistortSpec::None(32, 24);
  const FramePreparer preparer(info);
  io::Frame frame;
  frame.index = 7;
  frame.timestamp = 1.25;
  frame.exposure_ms = 8.0;
  frame.rgb = ImageRgb8(32, 24);
  frame.rgb(3, 4, 0) = 255;  // a red pixel
  const PreparedFrame prepared = preparer.Prepare(frame);
  EXPECT_EQ(prepared.id, 7);
  EXPECT_TRUE(prepared.has_exposure);
  EXPECT_DOUBLE_EQ(prepared.exposure, 8.0);
  EXPECT_NEAR(prepared.pyramid.images[0](3, 4, 0), 0.299f * 255, 1e-3);
  EXPECT_EQ(prepared.rgb(3, 4, 0), 255);
  // A frame of the wrong size is bad input naming the frame's file.
  frame.rgb = ImageRgb8(30, 24);
  frame.source = "rgb/0007.png";
  try {
    preparer.Prepare(frame);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rgb/0007.png"), std::string::npos);
  }
}

TEST(FramePreparer, ResponseDerivativeOfLinearResponseIsOne) {
  std::vector<float> linear(256);
  for (int i = 0; i < 256; ++i) linear[i] = static_cast<float>(i);
  const std::vector<float> d = ResponseDerivative(linear);
  for (int i = 0; i < 256; ++i) EXPECT_NEAR(d[i], 1.0f, 1e-4) << i;
  // A gamma-like G = 255 (x/255)²: B = 255 sqrt(I/255), B' = 0.5 sqrt(255/I).
  std::vector<float> gamma(256);
  for (int i = 0; i < 256; ++i) gamma[i] = 255.0f * (i / 255.0f) * (i / 255.0f);
  const std::vector<float> dg = ResponseDerivative(gamma);
  EXPECT_NEAR(dg[100], 0.5 * std::sqrt(255.0 / 100.5), 0.02);
}

}  // namespace
}  // namespace mgso::odometry
