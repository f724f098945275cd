#include "mgso/image/pyramid.h"

#include <cmath>

#include <gtest/gtest.h>

namespace mgso {
namespace {

TEST(Pyramid, DsoLevelCount) {
  EXPECT_EQ(NumPyramidLevels(640, 480), 4);   // 80×60 coarsest
  EXPECT_EQ(NumPyramidLevels(752, 480), 5);   // 47×30
  EXPECT_EQ(NumPyramidLevels(1200, 680), 4);  // 150×85: odd height stops it
  EXPECT_EQ(NumPyramidLevels(1280, 1024), 6);
  EXPECT_EQ(NumPyramidLevels(641, 480), 1);
  EXPECT_EQ(NumPyramidLevels(60, 60), 1);
}

TEST(Pyramid, MeanOfTwoByTwoBlocks) {
  ImageF image(4, 2);
  const float values[8] = {1, 3, 10, 20, 5, 7, 30, 40};
  for (int i = 0; i < 8; ++i) image.data()[i] = values[i];
  const ImageF half = Downsample2x2Mean(image);
  ASSERT_EQ(half.width(), 2);
  ASSERT_EQ(half.height(), 1);
  EXPECT_FLOAT_EQ(half(0, 0), 4.0f);
  EXPECT_FLOAT_EQ(half(1, 0), 25.0f);
  const auto levels = BuildMeanPyramid(ImageF(640, 480, 1.0f), 4);
  ASSERT_EQ(levels.size(), 4u);
  EXPECT_EQ(levels[3].width(), 80);
  EXPECT_EQ(levels[3].height(), 60);
}

// Both pyramids place level-1 pixel x at level-0 coordinate 2x + 0.5: a linear ramp
// I = x maps to I_1(x) = 2x + 0.5 (away from the clamped border).
TEST(Pyramid, BothPyramidsShareThePixelCentreRule) {
  ImageF ramp(16, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 16; ++x) ramp(x, y) = static_cast<float>(x) + 100.0f * y;
  const ImageF mean = Downsample2x2Mean(ramp);
  const ImageF gauss = DownsampleGaussian(ramp);
  for (int y = 1; y < 3; ++y) {
    for (int x = 1; x < 7; ++x) {
      EXPECT_FLOAT_EQ(mean(x, y), 2 * x + 0.5f + 100.0f * (2 * y + 0.5f));
      EXPECT_FLOAT_EQ(gauss(x, y), 2 * x + 0.5f + 100.0f * (2 * y + 0.5f));
    }
  }
}

TEST(Pyramid, GaussianSmoothsAndKeepsMeanAndChannels) {
  // A checkerboard of period 2 must vanish (the [1 3 3 1] kernel has a zero at Nyquist).
  ImageRgbF board(32, 32);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x)
      for (int c = 0; c < 3; ++c) board(x, y, c) = ((x + y) % 2 == 0 ? 1.0f : 0.0f) + c;
  const auto levels = BuildGaussianPyramid(board, 3);
  ASSERT_EQ(levels.size(), 3u);
  EXPECT_EQ(levels[2].width(), 8);
  for (int y = 1; y < 15; ++y) {
    for (int x = 1; x < 15; ++x) {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(levels[1](x, y, c), 0.5f + c, 1e-6);
    }
  }
}

}  // namespace
}  // namespace mgso
