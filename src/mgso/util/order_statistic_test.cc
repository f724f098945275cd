#include "mgso/util/order_statistic.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/util/random.h"

namespace mgso {
namespace {

// The plain reference: what std::nth_element leaves at position k.
float NthElement(std::vector<float> values, int k) {
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

TEST(ValueOfRankTest, MatchesNthElementOnRandomValuesOfEverySizeAndRank) {
  SplitMix64 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    const int m = 1 + static_cast<int>(rng.Below(kMaxOrderStatisticValues));
    // Half the trials draw from 4 values only, so that ties are common.
    const bool ties = trial % 2 == 0;
    std::vector<float> values(m);
    for (float& v : values) {
      v = ties ? static_cast<float>(rng.Below(4)) - 1.5f
               : static_cast<float>(rng.Below(1u << 20)) * 1e-3f - 300.0f;
    }
    for (int k = 0; k < m; ++k) {
      ASSERT_EQ(ValueOfRank(values.data(), m, k), NthElement(values, k))
          << "trial " << trial << ", m " << m << ", k " << k;
    }
  }
}

TEST(ValueOfRankTest, HandlesInfinitiesAmongTheValues) {
  const float inf = __builtin_inff();
  const std::vector<float> values = {3.0f, inf, -inf, 1.0f, inf};
  for (int k = 0; k < 5; ++k) EXPECT_EQ(ValueOfRank(values.data(), 5, k), NthElement(values, k));
}

TEST(ValueOfRankTest, MedianOfKnownValues) {
  const float values[] = {0.5f, 2.0f, 1.0f, 4.0f, 3.0f};
  EXPECT_EQ(ValueOfRank(values, 5, 2), 2.0f);
  EXPECT_EQ(ValueOfRank(values, 4, 2), 2.0f);  // {0.5, 1, 2, 4}
  EXPECT_EQ(ValueOfRank(values, 1, 0), 0.5f);
}

}  // namespace
}  // namespace mgso
