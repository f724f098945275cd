#include "mgso/splat/initialization.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mgso/util/error.h"

namespace mgso::splat {
namespace {

// A 10×10×10 grid of spacing 0.1: every interior point's 3 nearest neighbours are at 0.1,
// so the initial scale is exactly the spacing.
TEST(GaussiansFromPoints, ScaleIsTheNeighbourDistanceAndColourTheDcTerm) {
  std::vector<Vec3f> positions;
  std::vector<Vec3f> colors;
  for (int x = 0; x < 10; ++x)
    for (int y = 0; y < 10; ++y)
      for (int z = 0; z < 10; ++z) {
        positions.emplace_back(0.1f * x, 0.1f * y, 0.1f * z);
        colors.emplace_back(0.1f * x, 0.5f, 1.0f);
      }
  const Gaussians g = GaussiansFromPoints(positions, colors);
  ASSERT_EQ(g.size(), 1000);
  for (int i = 0; i < g.size(); ++i) {
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(std::exp(g.log_scale[3 * i + d]), 0.1f, 1e-5f);
    EXPECT_FLOAT_EQ(g.rotation[4 * i], 1.0f);
    EXPECT_FLOAT_EQ(g.rotation[4 * i + 1], 0.0f);
    EXPECT_NEAR(1.0 / (1.0 + std::exp(-double{g.opacity_logit[i]})), 0.1, 1e-6);
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(0.5f + kShC0 * g.color[3 * i + d], colors[i][d], 1e-6f);
      EXPECT_EQ(g.position[3 * i + d], positions[i][d]);
    }
  }
}

TEST(NeighbourScales, MeanOfTheSquaredDistances) {
  // Neighbours of the origin at 1, 2 and 3: √((1 + 4 + 9)/3).
  const std::vector<Vec3f> points = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {0, 0, 3}, {10, 10, 10}};
  const std::vector<float> scales = NeighbourScales(points, 3, 1e-7f);
  EXPECT_NEAR(scales[0], std::sqrt(14.0f / 3.0f), 1e-5f);
  EXPECT_EQ(NeighbourScales({{1, 2, 3}}, 3, 0.5f)[0], 0.5f);  // no neighbour: the fallback
  // A query subset: the same scales, neighbours still searched among all points.
  const std::vector<int> query = {4, 0};
  const std::vector<float> some = NeighbourScales(points, 3, 1e-7f, &query);
  ASSERT_EQ(some.size(), 2u);
  EXPECT_EQ(some[0], scales[4]);
  EXPECT_EQ(some[1], scales[0]);
}

TEST(GaussiansFromPoints, CapsAndFloorsTheScale) {
  InitializationOptions options;
  options.max_scale = 0.05f;
  const Gaussians far =
      GaussiansFromPoints({{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {1, 1, 1}}, options);
  EXPECT_NEAR(std::exp(far.log_scale[0]), 0.05f, 1e-6f);
  const Gaussians same = GaussiansFromPoints({{0, 0, 0}, {0, 0, 0}}, {{0, 0, 0}, {1, 1, 1}});
  EXPECT_NEAR(std::exp(same.log_scale[0]), InitializationOptions{}.min_scale, 1e-12f);
  EXPECT_THROW(GaussiansFromPoints({{0, 0, 0}}, {}), InputError);
  options.initial_opacity = 1.0f;
  EXPECT_THROW(options.Validate(), InputError);
}

}  // namespace
}  // namespace mgso::splat
