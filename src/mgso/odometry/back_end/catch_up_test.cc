#include "mgso/odometry/back_end/catch_up.h"

#include <gtest/gtest.h>

namespace mgso::odometry {
namespace {

TEST(CatchUpRule, OfflineMakesEveryRequestedKeyframe) {
  CatchUpRule rule(/*realtime=*/false);
  const CatchUpRule::Step step = rule.Next(/*requested=*/true, false, /*behind=*/10);
  EXPECT_TRUE(step.keyframe);
  EXPECT_TRUE(step.process);
  EXPECT_FALSE(step.demoted);
  EXPECT_FALSE(rule.keyframe_wanted());
}

TEST(CatchUpRule, RealTimeGivesTheKeyframeToTheNewestFrame) {
  CatchUpRule rule(/*realtime=*/true);
  // Asked for while two frames wait: demoted, still traced.
  CatchUpRule::Step step = rule.Next(true, false, 2);
  EXPECT_FALSE(step.keyframe);
  EXPECT_TRUE(step.demoted);
  EXPECT_TRUE(step.process);
  EXPECT_TRUE(rule.keyframe_wanted());
  // The next one still has one behind it: a plain frame.
  step = rule.Next(false, false, 1);
  EXPECT_FALSE(step.keyframe);
  EXPECT_FALSE(step.demoted);
  // The newest (queue empty) becomes the keyframe.
  step = rule.Next(false, false, 0);
  EXPECT_TRUE(step.keyframe);
  EXPECT_FALSE(rule.keyframe_wanted());
  // Afterwards frames with an empty queue are plain frames again.
  EXPECT_FALSE(rule.Next(false, false, 0).keyframe);
}

TEST(CatchUpRule, RequestWithAnEmptyQueueIsMadeAtOnce) {
  CatchUpRule rule(/*realtime=*/true);
  const CatchUpRule::Step step = rule.Next(true, false, 0);
  EXPECT_TRUE(step.keyframe);
  EXPECT_FALSE(step.demoted);
}

TEST(CatchUpRule, SkipsTracesOfNonKeyframesBeyondTheBacklog) {
  for (bool realtime : {false, true}) {
    CatchUpRule rule(realtime);
    EXPECT_TRUE(rule.Next(false, false, CatchUpRule::kTraceBacklog).process);
    EXPECT_FALSE(rule.Next(false, false, CatchUpRule::kTraceBacklog + 1).process);
  }
  // Offline a keyframe is processed however far behind.
  CatchUpRule offline(false);
  EXPECT_TRUE(offline.Next(true, false, 50).process);
  // Real time it is demoted and, with so much waiting, not even traced.
  CatchUpRule realtime(true);
  const CatchUpRule::Step step = realtime.Next(true, false, 50);
  EXPECT_TRUE(step.demoted);
  EXPECT_FALSE(step.process);
}

TEST(CatchUpRule, InitializationAndSegmentEndClearAWantedKeyframe) {
  CatchUpRule rule(/*realtime=*/true);
  rule.Next(true, false, 3);
  ASSERT_TRUE(rule.keyframe_wanted());
  rule.EndSegment();
  EXPECT_FALSE(rule.keyframe_wanted());
  EXPECT_FALSE(rule.Next(false, false, 0).keyframe);

  rule.Next(true, false, 3);
  // An initialization is processed whatever waits, keyframe as asked, never demoted.
  const CatchUpRule::Step init = rule.Next(true, /*initialization=*/true, 20);
  EXPECT_TRUE(init.keyframe);
  EXPECT_TRUE(init.process);
  EXPECT_FALSE(init.demoted);
  EXPECT_FALSE(rule.keyframe_wanted());
}

}  // namespace
}  // namespace mgso::odometry
