#include "mgso/odometry/back_end/distance_map.h"

#include <algorithm>
#include <cstdlib>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace mgso::odometry {
namespace {

// Distance of the alternating 8/4-neighbour search from one seed at offset (dx, dy): k steps
// (⌈k/2⌉ diagonal-capable, ⌊k/2⌋ axis-only) reach |dx| + |dy| ≤ k + ⌈k/2⌉, max ≤ k.
int SeedDistance(int dx, int dy) {
  const int a = std::abs(dx);
  const int b = std::abs(dy);
  int k = std::max(a, b);
  while (k + (k + 1) / 2 < a + b) ++k;
  return k;
}

// Brute force: the minimum over seeds (level-1 cells), capped as the map is.
std::vector<int> BruteForce(int w, int h, const std::vector<Eigen::Vector2i>& cells,
                            int max_distance) {
  std::vector<int> out(static_cast<std::size_t>(w) * h, DistanceMap::kUnreached);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (const Eigen::Vector2i& c : cells) {
        const int d = SeedDistance(x - c.x(), y - c.y());
        if (d <= max_distance) out[y * w + x] = std::min(out[y * w + x], d);
      }
    }
  }
  return out;
}

// The level-0 position of a level-1 cell's centre.
Eigen::Vector2f Level0(int x, int y) { return {2.0f * x + 0.5f, 2.0f * y + 0.5f}; }

TEST(DistanceMap, CellsOfLevelZeroPositions) {
  DistanceMap map;
  map.Reset(640, 480);
  EXPECT_EQ(map.grid_width(), 320);
  EXPECT_EQ(map.grid_height(), 240);
  int x;
  int y;
  // Level-0 pixels 2x and 2x + 1 average into level-1 pixel x.
  ASSERT_TRUE(map.CellOf(0.0f, 1.0f, &x, &y));
  EXPECT_EQ(x, 0);
  EXPECT_EQ(y, 0);
  ASSERT_TRUE(map.CellOf(7.0f, 6.0f, &x, &y));
  EXPECT_EQ(x, 3);
  EXPECT_EQ(y, 3);
  // Level-0 coordinates in [−0.5, 479.5) fall into cells 0..239.
  ASSERT_TRUE(map.CellOf(-0.4f, 479.4f, &x, &y));
  EXPECT_EQ(x, 0);
  EXPECT_EQ(y, 239);
  EXPECT_FALSE(map.CellOf(10.0f, 479.6f, &x, &y));
  EXPECT_FALSE(map.CellOf(-0.6f, 10.0f, &x, &y));
  EXPECT_FALSE(map.CellOf(640.0f, 10.0f, &x, &y));
  EXPECT_FALSE(map.CellOf(std::nanf(""), 10.0f, &x, &y));
  EXPECT_EQ(map.Distance(-5.0f, 3.0f), DistanceMap::kUnreached);
}

TEST(DistanceMap, HandBuiltConfiguration) {
  DistanceMap map;
  map.Reset(40, 30);  // 20 × 15 cells
  const std::vector<Eigen::Vector2f> points = {Level0(5, 5), Level0(14, 9)};
  map.AddPoints(points);
  map.Compute();
  // Around the seed at (5, 5): an 8-neighbour ring at 1, then 4-neighbour growth at 2.
  EXPECT_EQ(map.DistanceAtCell(5, 5), 0);
  EXPECT_EQ(map.DistanceAtCell(6, 6), 1);
  EXPECT_EQ(map.DistanceAtCell(4, 5), 1);
  EXPECT_EQ(map.DistanceAtCell(7, 5), 2);
  EXPECT_EQ(map.DistanceAtCell(7, 6), 2);
  EXPECT_EQ(map.DistanceAtCell(7, 7), 3);  // (2, 2): steps 8, 4, 8
  EXPECT_EQ(map.DistanceAtCell(8, 8), 4);  // (3, 3): two 8-steps and two 4-steps
  EXPECT_EQ(map.DistanceAtCell(0, 0), 7);
  EXPECT_EQ(map.DistanceAtCell(0, 5), 5);
  // Between the seeds: (10, 7) is (5, 2) from the first and (4, 2) from the second.
  EXPECT_EQ(map.DistanceAtCell(10, 7), 4);
  EXPECT_EQ(map.DistanceAtCell(19, 14), 7);  // (5, 5) from the second seed
  // Level-0 lookups read the cell.
  EXPECT_EQ(map.Distance(14.0f, 15.0f), map.DistanceAtCell(7, 7));
  // Everything equals the minimum over the seeds.
  EXPECT_EQ(map.distances(), BruteForce(20, 15, {{5, 5}, {14, 9}}, map.max_distance()));
}

TEST(DistanceMap, RangeIsCapped) {
  DistanceMap map(3);
  map.Reset(40, 40);
  const std::vector<Eigen::Vector2f> points = {Level0(0, 0)};
  map.AddPoints(points);
  map.Compute();
  EXPECT_EQ(map.DistanceAtCell(3, 0), 3);
  EXPECT_EQ(map.DistanceAtCell(4, 0), DistanceMap::kUnreached);
  EXPECT_EQ(map.DistanceAtCell(2, 2), 3);
  EXPECT_EQ(map.DistanceAtCell(3, 2), 3);
  EXPECT_EQ(map.DistanceAtCell(3, 3), DistanceMap::kUnreached);
}

TEST(DistanceMap, EmptyMapIsUnreached) {
  DistanceMap map;
  map.Reset(64, 48);
  map.Compute();
  for (int d : map.distances()) EXPECT_EQ(d, DistanceMap::kUnreached);
}

// Random seeds, then points added one at a time as activation does: the incremental map is
// the full recompute's after every addition, and both equal the brute-force minimum.
TEST(DistanceMap, IncrementalUpdateEqualsRecompute) {
  std::mt19937 rng(7);
  const int width = 160;
  const int height = 120;
  std::uniform_real_distribution<float> u(-2.0f, width + 1.0f);
  std::uniform_real_distribution<float> v(-2.0f, height + 1.0f);
  std::vector<Eigen::Vector2f> points;
  for (int i = 0; i < 60; ++i) points.emplace_back(u(rng), v(rng));

  DistanceMap incremental;
  incremental.Reset(width, height);
  incremental.AddPoints(points);
  incremental.Compute();
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2f p(u(rng), v(rng));
    incremental.AddPointAndUpdate(p.x(), p.y());
    points.push_back(p);
    if (i % 20 != 19) continue;
    DistanceMap full;
    full.Reset(width, height);
    full.AddPoints(points);
    full.Compute();
    ASSERT_EQ(incremental.distances(), full.distances()) << "after " << i + 1 << " additions";
  }
  std::vector<Eigen::Vector2i> cells;
  for (const Eigen::Vector2f& p : points) {
    int x;
    int y;
    if (incremental.CellOf(p.x(), p.y(), &x, &y)) cells.emplace_back(x, y);
  }
  EXPECT_EQ(incremental.distances(),
            BruteForce(width / 2, height / 2, cells, incremental.max_distance()));
}

TEST(DistanceMap, ActivationThresholdScalesWithType) {
  EXPECT_TRUE(FarEnoughToActivate(2.0f, 2.0f, 1));
  EXPECT_FALSE(FarEnoughToActivate(3.9f, 2.0f, 2));
  EXPECT_TRUE(FarEnoughToActivate(8.0f, 2.0f, 4));
  EXPECT_TRUE(FarEnoughToActivate(0.0f, 0.0f, 4));
}

}  // namespace
}  // namespace mgso::odometry
