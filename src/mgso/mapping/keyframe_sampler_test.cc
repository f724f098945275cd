#include "mgso/mapping/keyframe_sampler.h"

#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/util/error.h"

namespace mgso::mapping {
namespace {

std::map<int, int> Draw(TimesOfUseSampler& sampler, int n) {
  std::map<int, int> counts;
  for (int i = 0; i < n; ++i) ++counts[sampler.Next()];
  return counts;
}

TEST(TimesOfUseSampler, SpendsEveryCreditBeforeAnyRefill) {
  TimesOfUseSampler sampler(7);
  for (int id : {10, 11, 12}) sampler.Add(id, 2);
  const std::map<int, int> counts = Draw(sampler, 6);
  EXPECT_EQ(counts, (std::map<int, int>{{10, 2}, {11, 2}, {12, 2}}));
  EXPECT_EQ(sampler.refills(), 0);
  for (int id : {10, 11, 12}) EXPECT_EQ(sampler.RemainingUses(id), 0);
}

TEST(TimesOfUseSampler, RefillsCycleUniformlyWhenNothingIsNew) {
  TimesOfUseSampler sampler(3);
  for (int id = 0; id < 5; ++id) sampler.Add(id, 0);
  // Each refill gives every keyframe one use: 4 rounds of 5 draws use each exactly 4 times.
  const std::map<int, int> counts = Draw(sampler, 20);
  for (int id = 0; id < 5; ++id) EXPECT_EQ(counts.at(id), 4) << id;
  EXPECT_EQ(sampler.refills(), 4);
}

TEST(TimesOfUseSampler, NewKeyframesAreTrainedFirst) {
  TimesOfUseSampler sampler(11);
  for (int id = 0; id < 6; ++id) sampler.Add(id, 1);
  Draw(sampler, 6);  // every old credit spent
  sampler.Add(100, 3);
  // The new keyframe holds the only credit: its 3 uses come before any old keyframe's.
  for (int i = 0; i < 3; ++i) EXPECT_EQ(sampler.Next(), 100);
  EXPECT_EQ(sampler.refills(), 0);
  // Then a refill, and the walk covers all seven.
  const std::map<int, int> counts = Draw(sampler, 7);
  EXPECT_EQ(counts.size(), 7u);
  EXPECT_EQ(sampler.refills(), 1);
  EXPECT_EQ(sampler.TimesUsed(100), 4);
}

TEST(TimesOfUseSampler, EveryKeyframeGetsItsCreditPlusOneUsePerRefill) {
  // A keyframe joins every 10 draws with 4 uses. Its uses (drawn or still due) are its
  // credit plus one per refill since it joined: a new keyframe has 4 uses ahead of the
  // old ones, which only get more through refills.
  TimesOfUseSampler sampler(5);
  std::vector<int> refills_at_join;
  for (int id = 0; id < 10; ++id) {
    sampler.Add(id, 4);
    refills_at_join.push_back(sampler.refills());
    Draw(sampler, 10);
  }
  int total = 0;
  for (int id = 0; id < 10; ++id) {
    const int refills = sampler.refills() - refills_at_join[static_cast<std::size_t>(id)];
    EXPECT_EQ(sampler.TimesUsed(id) + sampler.RemainingUses(id), 4 + refills) << id;
    total += sampler.TimesUsed(id);
  }
  EXPECT_EQ(total, 100);
}

TEST(TimesOfUseSampler, OrderIsShuffledAndRepeatsForASeed) {
  auto sequence = [](std::uint64_t seed) {
    TimesOfUseSampler sampler(seed);
    for (int id = 0; id < 12; ++id) sampler.Add(id, 1);
    std::vector<int> order;
    for (int i = 0; i < 12; ++i) order.push_back(sampler.Next());
    return order;
  };
  EXPECT_EQ(sequence(1), sequence(1));
  EXPECT_NE(sequence(1), sequence(2));
  std::vector<int> identity(12);
  for (int i = 0; i < 12; ++i) identity[static_cast<std::size_t>(i)] = i;
  EXPECT_NE(sequence(1), identity);
}

TEST(TimesOfUseSampler, AddingAKnownIdAddsCredit) {
  TimesOfUseSampler sampler(0);
  sampler.Add(4, 1);
  sampler.Add(4, 2);
  EXPECT_EQ(sampler.size(), 1);
  EXPECT_EQ(sampler.RemainingUses(4), 3);
  sampler.AddUses(4, 2);
  EXPECT_EQ(sampler.RemainingUses(4), 5);
  EXPECT_THROW(sampler.AddUses(5, 1), InternalError);
}

TEST(TimesOfUseSampler, LossRefillDrawsInProportionToTheLoss) {
  TimesOfUseSampler sampler(5, TimesOfUseSampler::Refill::kLoss);
  for (int id : {1, 2, 3}) sampler.Add(id, 1);
  // Credit first, as with the uniform refill.
  EXPECT_EQ(Draw(sampler, 3), (std::map<int, int>{{1, 1}, {2, 1}, {3, 1}}));
  EXPECT_EQ(sampler.refills(), 0);
  sampler.SetLoss(1, 0.1);
  sampler.SetLoss(2, 0.9);
  sampler.SetLoss(3, 0.0);  // a perfect view is never drawn again
  const std::map<int, int> counts = Draw(sampler, 10000);
  EXPECT_EQ(counts.count(3), 0u);
  EXPECT_NEAR(counts.at(2) / 10000.0, 0.9, 0.02);
  EXPECT_EQ(sampler.refills(), 10000);
  EXPECT_EQ(sampler.RemainingUses(1), 0);  // a draw by loss spends no credit
  // A new keyframe's credit comes first again; without a loss it weighs as the largest.
  sampler.Add(4, 1);
  EXPECT_EQ(sampler.Next(), 4);
  const std::map<int, int> with_new = Draw(sampler, 10000);
  EXPECT_NEAR(with_new.at(4) / 10000.0, 0.9 / 1.9, 0.02);
}

TEST(TimesOfUseSampler, EmptySamplerIsAnInternalError) {
  TimesOfUseSampler sampler(0);
  EXPECT_TRUE(sampler.empty());
  EXPECT_THROW(sampler.Next(), InternalError);
}

}  // namespace
}  // namespace mgso::mapping
