#include "mgso/image/bilinear.h"

#include <random>

#include <gtest/gtest.h>

namespace mgso {
namespace {

ImageF RandomImage(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 255);
  ImageF image(w, h);
  for (std::size_t i = 0; i < image.num_values(); ++i) image.data()[i] = u(rng);
  return image;
}

TEST(Bilinear, ExactAtPixelCentresAndLinearBetween) {
  const ImageF image = RandomImage(6, 5, 1);
  EXPECT_FLOAT_EQ(SampleBilinear(image, 2.0f, 3.0f), image(2, 3));
  EXPECT_NEAR(SampleBilinear(image, 2.5f, 3.0f), 0.5f * (image(2, 3) + image(3, 3)), 1e-4);
  EXPECT_NEAR(SampleBilinear(image, 2.0f, 3.25f), 0.75f * image(2, 3) + 0.25f * image(2, 4), 1e-4);
}

TEST(Bilinear, DerivativeMatchesFiniteDifferences) {
  const ImageF image = RandomImage(10, 10, 2);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.6f, 7.4f);
  for (int i = 0; i < 50; ++i) {
    // Stay away from cell edges where the surface has kinks.
    float x = std::floor(u(rng)) + 0.2f + 0.6f * (i % 7) / 7.0f;
    float y = std::floor(u(rng)) + 0.2f + 0.6f * (i % 5) / 5.0f;
    float dx, dy;
    const float v = SampleBilinearWithDerivative(image, x, y, &dx, &dy);
    EXPECT_NEAR(v, SampleBilinear(image, x, y), 1e-3);
    const float h = 1e-2f;
    const float fd_x =
        (SampleBilinear(image, x + h, y) - SampleBilinear(image, x - h, y)) / (2 * h);
    const float fd_y =
        (SampleBilinear(image, x, y + h) - SampleBilinear(image, x, y - h)) / (2 * h);
    EXPECT_NEAR(dx, fd_x, 0.05f);
    EXPECT_NEAR(dy, fd_y, 0.05f);
  }
}

TEST(Bilinear, MultiChannel) {
  ImageGradF image(3, 3);
  for (int c = 0; c < 3; ++c) image(1, 1, c) = 4.0f * (c + 1);
  float out[3];
  SampleBilinear(image, 0.5f, 0.5f, out);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(out[c], c + 1.0f);
}

TEST(Bilinear, InsideTest) {
  EXPECT_TRUE(InsideForBilinear(0.0f, 0.0f, 4, 4));
  EXPECT_TRUE(InsideForBilinear(2.99f, 2.99f, 4, 4));
  EXPECT_FALSE(InsideForBilinear(3.0f, 1.0f, 4, 4));
  EXPECT_FALSE(InsideForBilinear(-0.01f, 1.0f, 4, 4));
}

}  // namespace
}  // namespace mgso
