#include "mgso/image/gradient.h"

#include <gtest/gtest.h>

namespace mgso {
namespace {

TEST(Gradient, CentralDifferencesOfALinearRamp) {
  // I = 3x + 5y: the gradient is (3, 5) everywhere inside, zero on the border.
  ImageF image(8, 6);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x) image(x, y) = 3.0f * x + 5.0f * y;
  const ImageGradF g = ComputeGradients(image);
  const ImageF mag = SquaredGradientMagnitude(g);
  for (int y = 0; y < 6; ++y) {
    for (int x = 0; x < 8; ++x) {
      EXPECT_EQ(g(x, y, 0), image(x, y));
      const bool inside = x > 0 && y > 0 && x < 7 && y < 5;
      EXPECT_FLOAT_EQ(g(x, y, 1), inside ? 3.0f : 0.0f) << x << "," << y;
      EXPECT_FLOAT_EQ(g(x, y, 2), inside ? 5.0f : 0.0f) << x << "," << y;
      EXPECT_FLOAT_EQ(mag(x, y), inside ? 34.0f : 0.0f);
    }
  }
}

TEST(Gradient, SignAndAxisOfASingleStep) {
  ImageF image(5, 5);
  image(3, 2) = 2.0f;  // bright pixel right of centre
  const ImageGradF g = ComputeGradients(image);
  EXPECT_FLOAT_EQ(g(2, 2, 1), 1.0f);  // increases towards +x at (2,2)
  EXPECT_FLOAT_EQ(g(2, 2, 2), 0.0f);
  EXPECT_FLOAT_EQ(g(3, 1, 2), 1.0f);  // increases towards +y (down) at (3,1)
  EXPECT_FLOAT_EQ(g(3, 3, 2), -1.0f);
}

}  // namespace
}  // namespace mgso
