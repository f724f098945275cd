#pragma once
// When a tracked frame becomes a keyframe (DSO's needToMakeKF): when the weighted optical
// flow since the keyframe or the brightness change is large,
//   w_g · (w_t·√f_t + w_r·√f_r + w_rt·√f_rt) / (W + H) + w_g · w_a · |ln a_rel| > 1,
// with DSO's weights w_t = 0.04·(640+480), w_r = 0, w_rt = 0.02·(640+480), w_a = 2 (so at
// 640×480 a mean translational flow of 25 px alone triggers one), or when the tracking RMSE
// exceeds twice the first RMSE against the current keyframe.

#include "mgso/odometry/front_end/coarse_tracker.h"
#include "mgso/util/options.h"

namespace mgso::odometry {

struct KeyframePolicyOptions {
  double global_weight = 1.0;                      // setting_kfGlobalWeight
  double translation_weight = 0.04 * (640 + 480);  // setting_maxShiftWeightT
  double rotation_weight = 0.0;                    // setting_maxShiftWeightR
  double full_weight = 0.02 * (640 + 480);         // setting_maxShiftWeightRT
  double affine_weight = 2.0;                      // setting_maxAffineWeight
  double rmse_factor = 2.0;

  template <class V>
  void VisitFields(V&& v) {
    v("global_weight", global_weight);
    v("translation_weight", translation_weight);
    v("rotation_weight", rotation_weight);
    v("full_weight", full_weight);
    v("affine_weight", affine_weight);
    v("rmse_factor", rmse_factor);
  }
  void Validate() const;
};

struct KeyframeDecision {
  bool needed = false;
  double flow_score = 0.0;  // the left-hand side of the flow/brightness rule (> 1 triggers)
  bool rmse_triggered = false;
};

// relative_a: a_rel of the frame against the keyframe (RelativeBrightness(...)[0]).
KeyframeDecision DecideKeyframe(const KeyframePolicyOptions& options, const FlowIndicators& flow,
                                double relative_a, double rmse, double first_rmse, int width,
                                int height);

}  // namespace mgso::odometry
