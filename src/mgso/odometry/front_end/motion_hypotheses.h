#pragma once
// Initial guesses for tracking a new frame and the search over them (DSO's
// FullSystem::trackNewCoarse): constant velocity, double and half of it, no motion since
// the last frame, no motion since the keyframe, and 26 small rotations (±0.02 quaternion
// parts) around constant velocity. Guesses are tried in that order; an attempt is aborted as
// soon as a level is worse than 1.5× the best so far, and the search stops once the RMSE is
// below 1.5× the previous frame's. When every guess fails the frame is lost.

#include <optional>
#include <vector>

#include "mgso/odometry/front_end/coarse_tracker.h"

namespace mgso::odometry {

// frame_from_ref guesses. Without the last two frames' poses only the identity is tried.
std::vector<SE3d> MakeMotionHypotheses(const SE3d& world_from_ref,
                                       const std::optional<SE3d>& world_from_last,
                                       const std::optional<SE3d>& world_from_prelast,
                                       double rotation_delta = 0.02);

struct FrameTrackResult {
  bool lost = true;
  CoarseTrackAttempt best;                                 // valid when !lost
  LevelResiduals achieved_rmse = UnknownLevelResiduals();  // best RMSE per level over attempts
  int hypotheses_tried = 0;
};

// Tracks `frame` against the tracker's reference, trying `hypotheses` in order with the
// brightness guess (the last frame's). last_rmse: the previous frame's achieved RMSE (NaN
// for none) for the early stop.
FrameTrackResult TrackWithHypotheses(CoarseTracker& tracker, const PreparedFrame& frame,
                                     const std::vector<SE3d>& hypotheses,
                                     const AffineBrightness& brightness_guess,
                                     const LevelResiduals& last_rmse);

}  // namespace mgso::odometry
