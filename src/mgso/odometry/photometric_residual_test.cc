#include "mgso/odometry/photometric_residual.h"

#include <set>

#include <gtest/gtest.h>

namespace mgso::odometry {
namespace {

TEST(PhotometricResidual, PatternIsDsosDiamond) {
  std::set<std::pair<int, int>> offsets;
  for (const auto& p : kResidualPattern) {
    offsets.insert({p[0], p[1]});
    EXPECT_LE(std::abs(p[0]) + std::abs(p[1]), kPatternPadding);
  }
  EXPECT_EQ(offsets.size(), 8u);
  EXPECT_TRUE(offsets.count({0, 0}));
  EXPECT_TRUE(offsets.count({2, 0}));
  EXPECT_TRUE(offsets.count({-1, 1}));
  EXPECT_FALSE(offsets.count({1, 0}));
}

TEST(PhotometricResidual, HuberEnergyIsQuadraticThenLinear) {
  EXPECT_FLOAT_EQ(HuberEnergy(3.0f), 9.0f);
  EXPECT_FLOAT_EQ(HuberEnergy(-9.0f), 81.0f);
  // Outside: 2k|r| − k².
  EXPECT_FLOAT_EQ(HuberEnergy(20.0f), 2 * 9 * 20 - 81.0f);
  EXPECT_FLOAT_EQ(HuberEnergy(-30.0f), 2 * 9 * 30 - 81.0f);
  EXPECT_FLOAT_EQ(HuberWeight(18.0f), 0.5f);
  EXPECT_FLOAT_EQ(HuberWeight(2.0f), 1.0f);
  // Continuous at the threshold.
  EXPECT_NEAR(HuberEnergy(9.0001f), HuberEnergy(8.9999f), 1e-2);
}

TEST(PhotometricResidual, GradientWeight) {
  EXPECT_FLOAT_EQ(GradientWeight(0.0f), 1.0f);
  EXPECT_FLOAT_EQ(GradientWeight(50.0f * 50.0f), std::sqrt(0.5f));
  EXPECT_LT(GradientWeight(1e6f), 0.05f);
}

TEST(PhotometricResidual, AdaptiveThresholdFollowsSeventiethPercentile) {
  EXPECT_FLOAT_EQ(AdaptiveEnergyThreshold({}), 512.0f);
  // 70th percentile of 0..99 is 70: x = √70.
  std::vector<float> energies;
  for (int i = 0; i < 100; ++i) energies.push_back(static_cast<float>(i));
  const float x = std::sqrt(70.0f);
  EXPECT_NEAR(AdaptiveEnergyThreshold(energies), (13.0f + 0.75f * x) * (13.0f + 0.75f * x), 1e-3);
  // Clean data (tiny energies) still gets at least 13².
  EXPECT_NEAR(AdaptiveEnergyThreshold(std::vector<float>(10, 0.0f)), 169.0f, 1e-4);
  EXPECT_FLOAT_EQ(kPatternOutlierEnergy, 1152.0f);
}

}  // namespace
}  // namespace mgso::odometry
