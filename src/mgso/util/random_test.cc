#include "mgso/util/random.h"

#include <array>
#include <vector>

#include <gtest/gtest.h>

namespace mgso {
namespace {

// The reference stream of SplitMix64 from state 1234567 (the values the published C code
// prints), so that an edit of the constants or the mixing cannot pass unnoticed.
TEST(SplitMix64, MatchesTheReferenceStream) {
  SplitMix64 rng(1234567);
  const std::array<std::uint64_t, 5> expected = {6457827717110365317ULL, 3203168211198807973ULL,
                                                 9817491932198370423ULL, 4593380528125082431ULL,
                                                 16408922859458223821ULL};
  for (std::uint64_t value : expected) EXPECT_EQ(rng.Next(), value);
}

TEST(SplitMix64, BelowStaysInRangeAndCoversIt) {
  SplitMix64 rng(42);
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 7000; ++i) {
    const std::uint64_t v = rng.Below(7);
    ASSERT_LT(v, 7u);
    ++counts[v];
  }
  for (int c : counts) EXPECT_NEAR(c, 1000, 150);
}

TEST(SplitMix64, UniformIsTheTop53BitsInTheUnitInterval) {
  SplitMix64 rng(1234567);
  EXPECT_EQ(rng.Uniform(), static_cast<double>(6457827717110365317ULL >> 11) / 9007199254740992.0);
  double sum = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / 10000.0, 0.5, 0.01);
  EXPECT_EQ(SplitMix64(0).Uniform(), static_cast<double>(SplitMix64(0).Next() >> 11) * 0x1.0p-53);
}

TEST(Mix64, IsABijectionOnSmallInputs) {
  EXPECT_EQ(Mix64(0), 0u);
  EXPECT_NE(Mix64(1), Mix64(2));
  EXPECT_NE(Mix64(1), 1u);
}

}  // namespace
}  // namespace mgso
