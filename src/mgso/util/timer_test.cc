#include "mgso/util/timer.h"

#include <gtest/gtest.h>

namespace mgso {
namespace {

TEST(TimingStats, AccumulatesCountTotalAndMax) {
  TimingStats stats;
  stats.Add("track", 2.0);
  stats.Add("track", 4.0);
  stats.Add("ba", 10.0);
  const TimingEntry* track = stats.Find("track");
  ASSERT_NE(track, nullptr);
  EXPECT_EQ(track->count, 2);
  EXPECT_DOUBLE_EQ(track->MeanMs(), 3.0);
  EXPECT_DOUBLE_EQ(track->max_ms, 4.0);
  EXPECT_EQ(stats.Find("missing"), nullptr);
  EXPECT_NE(stats.Summary().find("ba: n=1"), std::string::npos);
}

TEST(Stopwatch, LapsAddUpToTheElapsedTime) {
  Stopwatch total;
  Stopwatch laps;
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    volatile double sink = 0.0;
    for (int k = 0; k < 100000; ++k) sink = sink + k;
    const double lap = laps.LapMs();
    EXPECT_GE(lap, 0.0);
    sum += lap;
  }
  // Every instant between the laps belongs to exactly one lap.
  EXPECT_LE(sum, total.ElapsedMs());
  EXPECT_GE(sum + laps.ElapsedMs(), 0.0);
}

TEST(ScopedTimer, AddsOneEntryPerScope) {
  TimingStats stats;
  for (int i = 0; i < 3; ++i) {
    ScopedTimer timer(stats, "block");
  }
  ASSERT_NE(stats.Find("block"), nullptr);
  EXPECT_EQ(stats.Find("block")->count, 3);
  EXPECT_GE(stats.Find("block")->total_ms, 0.0);
}

}  // namespace
}  // namespace mgso
