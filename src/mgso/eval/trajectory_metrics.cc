#include "mgso/eval/trajectory_metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mgso::eval {
namespace {

// Rotation angle in [0, π] of a unit quaternion, 2·atan2(|v|, |w|): accurate near 0 and π,
// where acos((tr R − 1) / 2) loses half the digits.
double RotationAngle(const Eigen::Quaterniond& q) {
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

// P' = S·P for a world_from_cam pose P: rotation R_S R_P, position S·t_P (the camera centre
// moved by the similarity; the scale only acts on positions).
SE3d AlignPose(const Sim3d& alignment, const SE3d& pose) {
  return SE3d(alignment.rotation() * pose.rotation(), alignment * pose.translation());
}

// The index j > i of the pose nearest in time to t_i + delta, or −1 when none is within
// 10 % of delta of it.
int NearestAfter(const std::vector<PosePair>& pairs, int i, double delta) {
  const double target = pairs[i].timestamp + delta;
  const auto begin = pairs.begin() + i + 1;
  auto it = std::lower_bound(begin, pairs.end(), target,
                             [](const PosePair& p, double t) { return p.timestamp < t; });
  int best = -1;
  double best_dt = 0.1 * delta;
  for (auto c : {it, it == begin ? pairs.end() : it - 1}) {
    if (c == pairs.end()) continue;
    const double dt = std::abs(c->timestamp - target);
    if (dt <= best_dt) {
      best_dt = dt;
      best = static_cast<int>(c - pairs.begin());
    }
  }
  return best;
}

}  // namespace

std::vector<PosePair> AssociateByTimestamp(const std::vector<io::TimedPose>& estimated,
                                           const std::vector<io::TimedPose>& reference,
                                           double max_difference) {
  std::vector<PosePair> pairs;
  std::vector<bool> used(reference.size(), false);
  std::size_t j = 0;
  for (const io::TimedPose& e : estimated) {
    while (j + 1 < reference.size() && reference[j + 1].timestamp <= e.timestamp) ++j;
    // Candidates: the reference at or before e, and the one after it.
    int best = -1;
    double best_dt = max_difference;
    for (std::size_t k = j; k < std::min(reference.size(), j + 2); ++k) {
      const double dt = std::abs(reference[k].timestamp - e.timestamp);
      if (!used[k] && dt <= best_dt) {
        best_dt = dt;
        best = static_cast<int>(k);
      }
    }
    if (best < 0) continue;
    used[best] = true;
    pairs.push_back({e.timestamp, e.world_from_cam, reference[best].world_from_cam});
  }
  return pairs;
}

ErrorStatistics ComputeErrorStatistics(const std::vector<double>& errors) {
  ErrorStatistics s;
  const int n = static_cast<int>(errors.size());
  if (n == 0) return s;
  s.count = n;
  double sum = 0.0;
  double sum_sq = 0.0;
  for (double e : errors) {
    sum += e;
    sum_sq += e * e;
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  // Two-pass variance: Σ(e − mean)² / n (numpy.std), free of the cancellation of E[e²] − mean².
  double sum_dev = 0.0;
  for (double e : errors) sum_dev += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(sum_dev / n);
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  s.median = n % 2 == 1 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  return s;
}

double PathLength(const std::vector<Vec3d>& positions) {
  double length = 0.0;
  for (std::size_t i = 1; i < positions.size(); ++i) {
    length += (positions[i] - positions[i - 1]).norm();
  }
  return length;
}

std::optional<AteResult> ComputeAte(const std::vector<PosePair>& pairs, AlignmentType alignment) {
  const int n = static_cast<int>(pairs.size());
  if (n < 3) return std::nullopt;
  Eigen::Matrix3Xd source(3, n);
  Eigen::Matrix3Xd target(3, n);
  std::vector<Vec3d> reference_positions;
  for (int i = 0; i < n; ++i) {
    source.col(i) = pairs[i].estimated.translation();
    target.col(i) = pairs[i].reference.translation();
    reference_positions.push_back(pairs[i].reference.translation());
  }
  const auto transform = AlignPoints(source, target, alignment);
  if (!transform) return std::nullopt;
  AteResult result;
  result.num_poses = n;
  result.alignment = *transform;
  result.errors.resize(n);
  for (int i = 0; i < n; ++i) {
    result.errors[i] = (*transform * Vec3d(source.col(i)) - Vec3d(target.col(i))).norm();
  }
  const ErrorStatistics s = ComputeErrorStatistics(result.errors);
  result.rmse = s.rmse;
  result.mean = s.mean;
  result.median = s.median;
  result.max = s.max;
  result.min = s.min;
  result.std = s.std;
  result.path_length = PathLength(reference_positions);
  return result;
}

std::vector<std::pair<int, int>> RpePairIndices(const std::vector<PosePair>& pairs,
                                                const RpeOptions& options) {
  std::vector<std::pair<int, int>> ids;
  const int n = static_cast<int>(pairs.size());
  if (options.unit == DeltaUnit::kFrames) {
    const int d = std::max(1, static_cast<int>(std::lround(options.delta)));
    const int step = options.all_pairs ? 1 : d;
    for (int i = 0; i + d < n; i += step) ids.emplace_back(i, i + d);
    return ids;
  }
  for (int i = 0; i < n;) {
    const int j = NearestAfter(pairs, i, options.delta);
    if (j >= 0) ids.emplace_back(i, j);
    if (options.all_pairs || j < 0) {
      ++i;
    } else {
      i = j;
    }
  }
  return ids;
}

std::optional<RpeResult> ComputeRpe(const std::vector<PosePair>& pairs, const Sim3d& alignment,
                                    const RpeOptions& options) {
  const std::vector<std::pair<int, int>> ids = RpePairIndices(pairs, options);
  if (ids.empty()) return std::nullopt;
  RpeResult result;
  for (const auto& [i, j] : ids) {
    const SE3d reference_rel = pairs[i].reference.Inverse() * pairs[j].reference;
    const SE3d estimated_rel = AlignPose(alignment, pairs[i].estimated).Inverse() *
                               AlignPose(alignment, pairs[j].estimated);
    const SE3d error = reference_rel.Inverse() * estimated_rel;
    result.translation_errors.push_back(error.translation().norm());
    result.rotation_errors_deg.push_back(RotationAngle(error.unit_quaternion()) * 180.0 /
                                         std::numbers::pi);
    result.timestamps.push_back(pairs[j].timestamp);
  }
  result.translation = ComputeErrorStatistics(result.translation_errors);
  result.rotation_deg = ComputeErrorStatistics(result.rotation_errors_deg);
  return result;
}

}  // namespace mgso::eval
