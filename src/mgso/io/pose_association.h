#pragma once
// Associating ground-truth poses and depth images with frames by timestamp. The streams of
// a dataset are sampled at different times (TUM RGB-D: 30 Hz images, 100 Hz motion capture;
// EuRoC: 20 Hz images, 200 Hz ground truth), so each frame takes the pose nearest in time,
// or the one interpolated between its neighbours, within a tolerance.

#include <cstddef>
#include <optional>
#include <vector>

#include "mgso/geometry/se3.h"
#include "mgso/io/dataset.h"

namespace mgso::io {

enum class PoseAssociation {
  // The pose nearest in time (TUM's associate.py).
  kNearest,
  // Linear in translation and slerp in rotation between the two neighbours when both lie
  // within the tolerance, else the nearest: for high-rate ground truth (EuRoC, 200 Hz).
  kInterpolate,
};

// Index of the element of `sorted_times` (increasing) nearest to t, if it lies within
// tolerance of t; ties go to the earlier one.
std::optional<std::size_t> FindNearestTimestamp(const std::vector<double>& sorted_times, double t,
                                                double tolerance);

// a at alpha = 0, b at alpha = 1: translation linear, rotation along the shorter arc.
SE3d InterpolatePose(const SE3d& a, const SE3d& b, double alpha);

// The pose of `trajectory` (increasing timestamps) at t, or nullopt when no pose lies within
// tolerance. A pose whose timestamp equals t is returned exactly.
std::optional<SE3d> AssociatePose(const std::vector<TimedPose>& trajectory, double t,
                                  double tolerance, PoseAssociation mode);

// AssociatePose for every timestamp.
std::vector<std::optional<SE3d>> AssociatePoses(const std::vector<TimedPose>& trajectory,
                                                const std::vector<double>& timestamps,
                                                double tolerance, PoseAssociation mode);

}  // namespace mgso::io
