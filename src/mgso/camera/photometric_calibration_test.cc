#include "mgso/camera/photometric_calibration.h"

#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "mgso/image/image_io.h"
#include "mgso/testing/temp_dir.h"
#include "mgso/util/error.h"

namespace mgso {
namespace {

// A gamma-like inverse response with an offset, so that normalization matters.
std::vector<double> RawResponse(int n) {
  std::vector<double> values(n);
  for (int i = 0; i < n; ++i) values[i] = 10.0 + 3.0 * std::pow(i, 1.3);
  return values;
}

std::string ResponseLine(const std::vector<double>& values) {
  std::ostringstream line;
  line.precision(10);
  for (const double v : values) line << v << " ";
  line << "\n";
  return line.str();
}

class PhotometricCalibrationTest : public ::testing::Test {
 protected:
  std::string WriteVignette16(int width, int height) {
    ImageU16 image(width, height);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) image(x, y) = Vignette16(x, y);
    }
    std::string path = (dir_.path() / "vignette16.png").string();
    WriteImage(path, image);
    return path;
  }
  // Max 40000 at (2, 1).
  static std::uint16_t Vignette16(int x, int y) {
    return static_cast<std::uint16_t>(40000 - 1000 * std::abs(x - 2) - 3000 * std::abs(y - 1));
  }

  testing::ScopedTempDir dir_;
};

TEST_F(PhotometricCalibrationTest, IdentityByDefault) {
  const PhotometricCalibration calibration;
  EXPECT_FALSE(calibration.has_response());
  EXPECT_FALSE(calibration.has_vignette());
  ImageU8 raw(3, 2);
  raw(0, 0) = 0;
  raw(1, 0) = 17;
  raw(2, 1) = 255;
  const ImageF corrected = calibration.Correct(raw);
  EXPECT_EQ(corrected(0, 0), 0.0f);
  EXPECT_EQ(corrected(1, 0), 17.0f);
  EXPECT_EQ(corrected(2, 1), 255.0f);
  const PhotometricCalibration loaded = PhotometricCalibration::Load("", "");
  EXPECT_FALSE(loaded.has_response());
  EXPECT_EQ(loaded.inverse_response().size(), 256u);
}

TEST_F(PhotometricCalibrationTest, ResponseIsNormalizedOntoZeroTo255) {
  const std::vector<double> raw = RawResponse(256);
  const std::string path = dir_.WriteFile("pcalib.txt", ResponseLine(raw)).string();
  const PhotometricCalibration calibration = PhotometricCalibration::Load(path, "");
  ASSERT_TRUE(calibration.has_response());
  const std::vector<float>& g = calibration.inverse_response();
  ASSERT_EQ(g.size(), 256u);
  EXPECT_EQ(g[0], 0.0f);
  EXPECT_FLOAT_EQ(g[255], 255.0f);
  for (int i = 0; i < 256; ++i) {
    EXPECT_NEAR(g[i], 255.0 * (raw[i] - raw[0]) / (raw[255] - raw[0]), 1e-3) << i;
  }
  ImageU8 image(2, 1);
  image(0, 0) = 128;
  image(1, 0) = 3;
  const ImageF corrected = calibration.Correct(image);
  EXPECT_FLOAT_EQ(corrected(0, 0), g[128]);
  EXPECT_FLOAT_EQ(corrected(1, 0), g[3]);
  // Mid-grey maps below 128 for this convex response.
  EXPECT_LT(corrected(0, 0), 128.0f);
}

TEST_F(PhotometricCalibrationTest, LongerResponseIsNormalizedByItsLastValueAsDsoDoes) {
  const std::vector<double> raw = RawResponse(1024);
  const std::string path = dir_.WriteFile("pcalib.txt", ResponseLine(raw)).string();
  const PhotometricCalibration calibration = PhotometricCalibration::Load(path, "");
  const std::vector<float>& g = calibration.inverse_response();
  ASSERT_EQ(g.size(), 1024u);
  EXPECT_FLOAT_EQ(g[1023], 255.0f);
  EXPECT_NEAR(g[255], 255.0 * (raw[255] - raw[0]) / (raw[1023] - raw[0]), 1e-3);
}

TEST_F(PhotometricCalibrationTest, VignetteDividesAfterTheResponse) {
  const std::string response =
      dir_.WriteFile("pcalib.txt", ResponseLine(RawResponse(256))).string();
  const std::string vignette = WriteVignette16(5, 3);
  const PhotometricCalibration calibration = PhotometricCalibration::Load(response, vignette, 5, 3);
  ASSERT_TRUE(calibration.has_vignette());
  const ImageF& v = calibration.vignette();
  ASSERT_TRUE(v.SameSize(5, 3));
  EXPECT_FLOAT_EQ(v(2, 1), 1.0f);
  EXPECT_FLOAT_EQ(v(0, 0), Vignette16(0, 0) / 40000.0f);
  EXPECT_FLOAT_EQ(v(4, 2), Vignette16(4, 2) / 40000.0f);

  ImageU8 raw(5, 3, 200);
  raw(4, 2) = 50;
  const ImageF corrected = calibration.Correct(raw);
  const std::vector<float>& g = calibration.inverse_response();
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 5; ++x) {
      EXPECT_NEAR(corrected(x, y), g[raw(x, y)] * 40000.0f / Vignette16(x, y), 1e-3) << x << y;
    }
  }

  ImageRgb8 rgb(5, 3);
  rgb(1, 2, 0) = 10;
  rgb(1, 2, 1) = 100;
  rgb(1, 2, 2) = 250;
  const ImageRgbF corrected_rgb = calibration.CorrectRgb(rgb);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(corrected_rgb(1, 2, c), g[rgb(1, 2, c)] / v(1, 2), 1e-3);
  }
  EXPECT_EQ(corrected_rgb(0, 0, 0), 0.0f);
}

TEST_F(PhotometricCalibrationTest, EightBitVignetteAndZeroPixels) {
  ImageU8 image(3, 2, 100);
  image(1, 0) = 200;
  image(2, 1) = 0;
  const std::string path = (dir_.path() / "vignette8.png").string();
  WriteImage(path, image);
  const PhotometricCalibration calibration = PhotometricCalibration::Load("", path, 3, 2);
  EXPECT_FALSE(calibration.has_response());
  EXPECT_FLOAT_EQ(calibration.vignette()(1, 0), 1.0f);
  EXPECT_FLOAT_EQ(calibration.vignette()(0, 0), 0.5f);
  const ImageF corrected = calibration.Correct(ImageU8(3, 2, 60));
  EXPECT_FLOAT_EQ(corrected(0, 0), 120.0f);
  EXPECT_FLOAT_EQ(corrected(1, 0), 60.0f);
  EXPECT_EQ(corrected(2, 1), 0.0f);  // No light reaches a V = 0 pixel.
}

TEST_F(PhotometricCalibrationTest, FromValues) {
  std::vector<float> response(256);
  for (int i = 0; i < 256; ++i) response[i] = 2.0f * i + 4.0f;
  ImageF vignette(2, 1);
  vignette(0, 0) = 4.0f;
  vignette(1, 0) = 2.0f;
  const PhotometricCalibration calibration = PhotometricCalibration::FromValues(response, vignette);
  EXPECT_FLOAT_EQ(calibration.inverse_response()[10], 10.0f);
  EXPECT_FLOAT_EQ(calibration.vignette()(1, 0), 0.5f);
  ImageU8 raw(2, 1, 10);
  EXPECT_FLOAT_EQ(calibration.Correct(raw)(1, 0), 20.0f);
  EXPECT_THROW(PhotometricCalibration::FromValues(std::vector<float>(255, 1.0f), ImageF()),
               InputError);
}

TEST_F(PhotometricCalibrationTest, BadResponseFiles) {
  auto expect_error = [&](const std::string& contents, const std::string& fragment) {
    const std::string path = dir_.WriteFile("bad_pcalib.txt", contents).string();
    try {
      PhotometricCalibration::Load(path, "");
      ADD_FAILURE() << "accepted " << fragment;
    } catch (const InputError& error) {
      EXPECT_EQ(error.source(), path);
      EXPECT_EQ(error.line(), 1);
      EXPECT_NE(std::string(error.what()).find("bad_pcalib.txt:1:"), std::string::npos);
      EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
    }
  };
  expect_error(ResponseLine(RawResponse(255)), "has 255 values; expected at least 256");
  std::vector<double> decreasing = RawResponse(256);
  decreasing[100] = decreasing[99];
  expect_error(ResponseLine(decreasing), "strictly increasing, but value 101");
  std::vector<double> values = RawResponse(256);
  std::string line = ResponseLine(values);
  expect_error("abc " + line, "'abc' (value 1) is not a finite number");
  expect_error("", "empty file");

  const std::string missing = (dir_.path() / "nope.txt").string();
  try {
    PhotometricCalibration::Load(missing, "");
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.source(), missing);
    EXPECT_NE(std::string(error.what()).find("does not exist"), std::string::npos);
  }
  // A device (which never ends) is refused before any read.
  try {
    PhotometricCalibration::Load("/dev/zero", "");
    FAIL();
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("not a regular file"), std::string::npos);
  }
}

TEST_F(PhotometricCalibrationTest, BadVignettes) {
  const std::string vignette = WriteVignette16(5, 3);
  try {
    PhotometricCalibration::Load("", vignette, 640, 480);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.source(), vignette);
    EXPECT_NE(std::string(error.what()).find("5x3"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("640x480"), std::string::npos) << error.what();
  }
  // Without an expected size, the mismatch surfaces at Correct().
  const PhotometricCalibration unchecked = PhotometricCalibration::Load("", vignette);
  EXPECT_THROW(unchecked.Correct(ImageU8(4, 3)), InputError);
  EXPECT_THROW(unchecked.CorrectRgb(ImageRgb8(5, 4)), InputError);

  const std::string not_an_image = dir_.WriteFile("vignette.png", "not a png").string();
  EXPECT_THROW(PhotometricCalibration::Load("", not_an_image), InputError);
  EXPECT_THROW(PhotometricCalibration::Load("", (dir_.path() / "none.png").string()), InputError);
  const std::string black = (dir_.path() / "black.png").string();
  WriteImage(black, ImageU8(5, 3, 0));
  EXPECT_THROW(PhotometricCalibration::Load("", black), InputError);
}

}  // namespace
}  // namespace mgso
