#include "mgso/odometry/front_end/keyframe_policy.h"

#include <cmath>

namespace mgso::odometry {

void KeyframePolicyOptions::Validate() const {
  Require(global_weight > 0, "odometry.keyframe.global_weight", "must be positive");
  Require(translation_weight >= 0 && rotation_weight >= 0 && full_weight >= 0 && affine_weight >= 0,
          "odometry.keyframe.*_weight", "must be non-negative");
  Require(rmse_factor > 1, "odometry.keyframe.rmse_factor", "must exceed 1");
}

KeyframeDecision DecideKeyframe(const KeyframePolicyOptions& options, const FlowIndicators& flow,
                                double relative_a, double rmse, double first_rmse, int width,
                                int height) {
  KeyframeDecision decision;
  const double size = width + height;
  decision.flow_score =
      options.global_weight * (options.translation_weight * std::sqrt(flow.translation) / size +
                               options.rotation_weight * std::sqrt(flow.rotation) / size +
                               options.full_weight * std::sqrt(flow.full) / size +
                               options.affine_weight * std::abs(std::log(relative_a)));
  decision.rmse_triggered = first_rmse > 0 && options.rmse_factor * first_rmse < rmse;
  decision.needed = decision.flow_score > 1 || decision.rmse_triggered;
  return decision;
}

}  // namespace mgso::odometry
