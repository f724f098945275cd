#include "mgso/odometry/odometry_options.h"

#include <cmath>

#include "mgso/util/thread_priority.h"

namespace mgso::odometry {

void OdometryOptions::Validate() const {
  if (photometric_mode != "auto") ParsePhotometricMode(photometric_mode, "option photometric_mode");
  Require(point_density >= 100, "odometry.point_density", "must be at least 100");
  Require(immature_density >= 100, "odometry.immature_density", "must be at least 100");
  Require(min_frames >= 2 && max_frames >= min_frames, "odometry.max_frames",
          "needs 2 <= min_frames <= max_frames");
  Require(min_points_remaining >= 0 && min_points_remaining < 1, "odometry.min_points_remaining",
          "must be in [0, 1)");
  Require(initialization_failure_rmse.size() == 3, "odometry.initialization_failure_rmse",
          "needs 3 values (2nd, 3rd, 4th keyframe)");
  Require(IsThreadPriority(point_thread_priority), "odometry.point_thread_priority",
          "must be normal, nice10, nice19 or idle");
  Require(std::isfinite(wait_for_keyframe_flow_score) && wait_for_keyframe_flow_score >= 0,
          "odometry.wait_for_keyframe_flow_score", "must be finite and non-negative");
  selection.Validate();
  tracker.Validate();
  keyframe.Validate();
  initializer.Validate();
  trace.Validate();
  activation.Validate();
  window.Validate();
}

PhotometricMode ResolvePhotometricMode(const std::string& option, bool calibrated_input) {
  if (option == "auto") {
    return calibrated_input ? PhotometricMode::kCalibrated : PhotometricMode::kFree;
  }
  return ParsePhotometricMode(option, "option photometric_mode");
}

}  // namespace mgso::odometry
