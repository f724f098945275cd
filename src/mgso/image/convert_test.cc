#include "mgso/image/convert.h"

#include <gtest/gtest.h>

namespace mgso {
namespace {

TEST(Convert, GrayUsesLumaWeights) {
  ImageRgb8 rgb(2, 1);
  rgb(0, 0, 0) = 255;  // pure red
  rgb(1, 0, 2) = 255;  // pure blue
  const ImageF gray = RgbToGray(rgb);
  EXPECT_NEAR(gray(0, 0), 0.299f * 255, 1e-3);
  EXPECT_NEAR(gray(1, 0), 0.114f * 255, 1e-3);
}

TEST(Convert, FloatRoundTripIsExact) {
  ImageRgb8 rgb(16, 3);
  for (std::size_t i = 0; i < rgb.num_values(); ++i) rgb.data()[i] = static_cast<uint8_t>(i * 5);
  const ImageRgb8 back = ToRgb8(ToFloatRgb(rgb));
  for (std::size_t i = 0; i < rgb.num_values(); ++i) ASSERT_EQ(back.data()[i], rgb.data()[i]);
}

TEST(Convert, ClampsOutOfRange) {
  ImageF f(3, 1);
  f(0, 0) = -4;
  f(1, 0) = 300;
  f(2, 0) = 127.6f;
  const ImageU8 u = ToU8(f);
  EXPECT_EQ(u(0, 0), 0);
  EXPECT_EQ(u(1, 0), 255);
  EXPECT_EQ(u(2, 0), 128);
}

}  // namespace
}  // namespace mgso
