#include "mgso/odometry/front_end/motion_hypotheses.h"

#include <cmath>

namespace mgso::odometry {
namespace {

SE3d RotationOnly(double w, double x, double y, double z) {
  return SE3d(SO3d::FromQuaternion(Eigen::Quaterniond(w, x, y, z)), Vec3d::Zero());
}

}  // namespace

std::vector<SE3d> MakeMotionHypotheses(const SE3d& world_from_ref,
                                       const std::optional<SE3d>& world_from_last,
                                       const std::optional<SE3d>& world_from_prelast,
                                       double rotation_delta) {
  if (!world_from_last || !world_from_prelast) return {SE3d()};
  const SE3d last_from_ref = world_from_last->Inverse() * world_from_ref;
  // Constant velocity: the motion from the last frame to the new one equals the motion
  // from the frame before to the last.
  const SE3d prelast_from_last = world_from_prelast->Inverse() * *world_from_last;
  const SE3d new_from_last = prelast_from_last.Inverse();
  std::vector<SE3d> tries;
  tries.reserve(31);
  tries.push_back(new_from_last * last_from_ref);                  // constant motion
  tries.push_back(new_from_last * new_from_last * last_from_ref);  // double (a skipped frame)
  tries.push_back(SE3d::Exp(0.5 * prelast_from_last.Log()).Inverse() * last_from_ref);  // half
  tries.push_back(last_from_ref);  // no motion since last
  tries.push_back(SE3d());         // no motion since keyframe
  const double d = rotation_delta;
  const SE3d constant = new_from_last * last_from_ref;
  auto add_rotation = [&](double x, double y, double z) {
    tries.push_back(constant * RotationOnly(1, x, y, z));
  };
  for (const double s : {d, -d}) {  // 6 single-axis rotations
    add_rotation(s, 0, 0);
    add_rotation(0, s, 0);
    add_rotation(0, 0, s);
  }
  for (const double s0 : {d, -d}) {  // 12 two-axis rotations
    for (const double s1 : {d, -d}) {
      add_rotation(s0, s1, 0);
      add_rotation(0, s0, s1);
      add_rotation(s0, 0, s1);
    }
  }
  for (const double s0 : {d, -d}) {  // 8 three-axis rotations
    for (const double s1 : {d, -d}) {
      for (const double s2 : {d, -d}) add_rotation(s0, s1, s2);
    }
  }
  return tries;
}

FrameTrackResult TrackWithHypotheses(CoarseTracker& tracker, const PreparedFrame& frame,
                                     const std::vector<SE3d>& hypotheses,
                                     const AffineBrightness& brightness_guess,
                                     const LevelResiduals& last_rmse) {
  FrameTrackResult result;
  const double retrack = tracker.options().retrack_threshold;
  for (const SE3d& guess : hypotheses) {
    CoarseTrackAttempt attempt =
        tracker.Track(frame, guess, brightness_guess, result.achieved_rmse);
    ++result.hypotheses_tried;
    const bool better = attempt.good && std::isfinite(attempt.rmse[0]) &&
                        !(attempt.rmse[0] >= result.achieved_rmse[0]);
    if (better) {
      result.best = attempt;
      result.lost = false;
    }
    // Keep the best RMSE reached per level (bounds later attempts' early abort).
    if (!result.lost) {
      for (int l = 0; l < kMaxPyramidLevels; ++l) {
        if (!std::isfinite(result.achieved_rmse[l]) || result.achieved_rmse[l] > attempt.rmse[l]) {
          result.achieved_rmse[l] = attempt.rmse[l];
        }
      }
    }
    if (!result.lost && result.achieved_rmse[0] < last_rmse[0] * retrack) break;
  }
  return result;
}

}  // namespace mgso::odometry
