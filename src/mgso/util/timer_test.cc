#include "mgso/util/timer.h"

#include <chrono>
#include <thread>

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

TEST(Stopwatch, LapsCoverTheirIntervalsAndNoMore) {
  Stopwatch total;  // started first: it spans every lap
  Stopwatch laps;
  double sum = 0.0;
  for (int ms : {3, 1, 2}) {
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    const double lap = laps.LapMs();
    EXPECT_GE(lap, ms);  // a lap holds at least what happened in it
    sum += lap;
  }
  // Laps do not overlap: together they fit in the time since before the first.
  EXPECT_LE(sum, total.ElapsedMs());
  EXPECT_GE(sum, 6.0);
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
