#include "mgso/io/pose_association.h"

#include <algorithm>

namespace mgso::io {
namespace {

// First index whose time is >= t.
std::size_t LowerBound(const std::vector<TimedPose>& trajectory, double t) {
  return static_cast<std::size_t>(
      std::lower_bound(trajectory.begin(), trajectory.end(), t,
                       [](const TimedPose& pose, double time) { return pose.timestamp < time; }) -
      trajectory.begin());
}

}  // namespace

std::optional<std::size_t> FindNearestTimestamp(const std::vector<double>& sorted_times, double t,
                                                double tolerance) {
  const auto upper = std::lower_bound(sorted_times.begin(), sorted_times.end(), t);
  std::optional<std::size_t> best;
  double best_distance = tolerance;
  if (upper != sorted_times.begin()) {
    const double distance = t - *(upper - 1);
    if (distance <= best_distance) {
      best = static_cast<std::size_t>(upper - 1 - sorted_times.begin());
      best_distance = distance;
    }
  }
  if (upper != sorted_times.end()) {
    const double distance = *upper - t;
    if (distance <= tolerance && (!best || distance < best_distance)) {
      best = static_cast<std::size_t>(upper - sorted_times.begin());
    }
  }
  return best;
}

SE3d InterpolatePose(const SE3d& a, const SE3d& b, double alpha) {
  const Quatd q = a.unit_quaternion().slerp(alpha, b.unit_quaternion());
  const Vec3d t = (1.0 - alpha) * a.translation() + alpha * b.translation();
  return SE3d(SO3d::FromQuaternion(q), t);
}

std::optional<SE3d> AssociatePose(const std::vector<TimedPose>& trajectory, double t,
                                  double tolerance, PoseAssociation mode) {
  const std::size_t upper = LowerBound(trajectory, t);
  if (upper < trajectory.size() && trajectory[upper].timestamp == t) {
    return trajectory[upper].world_from_cam;
  }
  const bool has_before = upper > 0 && t - trajectory[upper - 1].timestamp <= tolerance;
  const bool has_after = upper < trajectory.size() && trajectory[upper].timestamp - t <= tolerance;
  if (mode == PoseAssociation::kInterpolate && has_before && has_after) {
    const TimedPose& a = trajectory[upper - 1];
    const TimedPose& b = trajectory[upper];
    // Both differences are of nearby doubles, hence exact (Sterbenz): alpha keeps the full
    // precision even at EuRoC's 1.4e9 s timestamps.
    const double alpha = (t - a.timestamp) / (b.timestamp - a.timestamp);
    return InterpolatePose(a.world_from_cam, b.world_from_cam, alpha);
  }
  if (has_before && has_after) {
    const double before = t - trajectory[upper - 1].timestamp;
    const double after = trajectory[upper].timestamp - t;
    return (before <= after ? trajectory[upper - 1] : trajectory[upper]).world_from_cam;
  }
  if (has_before) return trajectory[upper - 1].world_from_cam;
  if (has_after) return trajectory[upper].world_from_cam;
  return std::nullopt;
}

std::vector<std::optional<SE3d>> AssociatePoses(const std::vector<TimedPose>& trajectory,
                                                const std::vector<double>& timestamps,
                                                double tolerance, PoseAssociation mode) {
  std::vector<std::optional<SE3d>> poses;
  poses.reserve(timestamps.size());
  for (double t : timestamps) poses.push_back(AssociatePose(trajectory, t, tolerance, mode));
  return poses;
}

}  // namespace mgso::io
