#include "mgso/odometry/front_end/keyframe_policy.h"

#include <cmath>

#include <gtest/gtest.h>

namespace mgso::odometry {
namespace {

TEST(KeyframePolicy, TranslationFlowOfTwentyFivePixelsTriggersAtVga) {
  const KeyframePolicyOptions options;
  FlowIndicators flow;
  // 0.04·1120·√f/1120 = 1 at √f = 25 px.
  flow.translation = 24.0 * 24.0;
  EXPECT_FALSE(DecideKeyframe(options, flow, 1.0, 5.0, 5.0, 640, 480).needed);
  flow.translation = 26.0 * 26.0;
  const KeyframeDecision decision = DecideKeyframe(options, flow, 1.0, 5.0, 5.0, 640, 480);
  EXPECT_TRUE(decision.needed);
  EXPECT_NEAR(decision.flow_score, 26.0 / 25.0, 1e-12);
}

TEST(KeyframePolicy, WeightsCombineFlowAndBrightness) {
  const KeyframePolicyOptions options;
  FlowIndicators flow;
  flow.translation = 10.0 * 10.0;   // contributes 0.4
  flow.full = 20.0 * 20.0;          // contributes 0.02·20 = 0.4
  flow.rotation = 1e6;              // weight 0: ignored
  const double a = std::exp(0.15);  // 2·0.15 = 0.3
  const KeyframeDecision decision = DecideKeyframe(options, flow, a, 5.0, 5.0, 640, 480);
  EXPECT_NEAR(decision.flow_score, 1.1, 1e-9);
  EXPECT_TRUE(decision.needed);
  EXPECT_FALSE(DecideKeyframe(options, flow, 1.0, 5.0, 5.0, 640, 480).needed);  // 0.8
}

TEST(KeyframePolicy, ScoreIsNormalizedByImageSize) {
  const KeyframePolicyOptions options;
  FlowIndicators flow;
  flow.translation = 20.0 * 20.0;
  // Half-size images: the same pixel flow is twice the relative motion.
  EXPECT_FALSE(DecideKeyframe(options, flow, 1.0, 1.0, 1.0, 640, 480).needed);
  EXPECT_TRUE(DecideKeyframe(options, flow, 1.0, 1.0, 1.0, 320, 240).needed);
}

TEST(KeyframePolicy, RmseDoublingTriggers) {
  const KeyframePolicyOptions options;
  const FlowIndicators none;
  EXPECT_FALSE(DecideKeyframe(options, none, 1.0, 9.9, 5.0, 640, 480).needed);
  const KeyframeDecision decision = DecideKeyframe(options, none, 1.0, 10.1, 5.0, 640, 480);
  EXPECT_TRUE(decision.needed);
  EXPECT_TRUE(decision.rmse_triggered);
}

TEST(KeyframePolicy, GlobalWeightScalesTheFlowRule) {
  KeyframePolicyOptions options;
  options.global_weight = 2.0;
  FlowIndicators flow;
  flow.translation = 13.0 * 13.0;  // 0.52 · 2
  EXPECT_TRUE(DecideKeyframe(options, flow, 1.0, 1.0, 1.0, 640, 480).needed);
  options.rmse_factor = 0.5;
  EXPECT_THROW(options.Validate(), InputError);
}

}  // namespace
}  // namespace mgso::odometry
