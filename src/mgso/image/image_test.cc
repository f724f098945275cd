#include "mgso/image/image.h"

#include <cstdint>

#include <gtest/gtest.h>

namespace mgso {
namespace {

TEST(Image, LayoutIsRowMajorInterleaved) {
  ImageRgb8 image(4, 3);
  EXPECT_EQ(image.width(), 4);
  EXPECT_EQ(image.height(), 3);
  EXPECT_EQ(image.num_pixels(), 12u);
  EXPECT_EQ(image.num_values(), 36u);
  image(2, 1, 1) = 7;
  EXPECT_EQ(image.data()[(1 * 4 + 2) * 3 + 1], 7);
  EXPECT_EQ(image.row(1)[2 * 3 + 1], 7);
  EXPECT_EQ(image.Index(2, 1), 6);
}

TEST(Image, StartsZeroAndIsAligned) {
  ImageF image(17, 5);
  for (std::size_t i = 0; i < image.num_values(); ++i) ASSERT_EQ(image.data()[i], 0.0f);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(image.data()) % 64, 0u);
  image.Fill(2.5f);
  EXPECT_EQ(image(16, 4), 2.5f);
}

TEST(Image, BoundsAndCopies) {
  ImageU8 image(3, 2, 9);
  EXPECT_TRUE(image.InBounds(2, 1));
  EXPECT_FALSE(image.InBounds(3, 1));
  EXPECT_FALSE(image.InBounds(-1, 0));
  ImageU8 copy = image;
  copy(0, 0) = 1;
  EXPECT_EQ(image(0, 0), 9);
  EXPECT_TRUE(copy.SameSize(image));
  EXPECT_TRUE(ImageU8().empty());
}

}  // namespace
}  // namespace mgso
