#include "mgso/splat/gaussians.h"

#include <gtest/gtest.h>

namespace mgso::splat {
namespace {

Gaussians Numbered(int n, int degree) {
  Gaussians g = Gaussians::Zeros(n, degree);
  for (int p = 0; p < kNumParams; ++p) {
    std::vector<float>& data = g.Data(static_cast<Param>(p));
    for (std::size_t k = 0; k < data.size(); ++k) data[k] = static_cast<float>(100 * p + k);
  }
  return g;
}

TEST(Gaussians, ShapesFollowTheDegree) {
  const Gaussians g = Gaussians::Zeros(4, 3);
  EXPECT_EQ(g.size(), 4);
  EXPECT_EQ(g.Dims(Param::kShRest), 45);
  EXPECT_EQ(g.sh_rest.size(), 4u * 45);
  EXPECT_EQ(g.rotation.size(), 16u);
  EXPECT_TRUE(Gaussians::Zeros(2, 0).sh_rest.empty());
}

TEST(Gaussians, CompactAndAppendKeepRowsAligned) {
  Gaussians g = Numbered(5, 1);
  const Gaussians original = g;
  const std::vector<std::uint8_t> keep = {1, 0, 1, 0, 1};
  g.Compact(keep);
  ASSERT_EQ(g.size(), 3);
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    const int d = g.Dims(param);
    for (int row = 0; row < 3; ++row) {
      for (int k = 0; k < d; ++k) {
        EXPECT_EQ(g.Data(param)[row * d + k], original.Data(param)[(2 * row) * d + k]);
      }
    }
  }
  g.AppendRow(original, 3);
  g.AppendZeros(2);
  ASSERT_EQ(g.size(), 6);
  EXPECT_EQ(g.position[3 * 3], original.position[3 * 3]);
  EXPECT_EQ(g.rotation[5 * 4], 0.0f);
  EXPECT_EQ(g.sh_rest.size(), 6u * 9);
}

}  // namespace
}  // namespace mgso::splat
