#include "mgso/eval/trajectory_metrics.h"

#include <algorithm>
#include <cmath>

namespace mgso::eval {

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
  std::vector<double> errors(n);
  double sum_sq = 0.0;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    errors[i] = (*transform * Vec3d(source.col(i)) - Vec3d(target.col(i))).norm();
    sum_sq += errors[i] * errors[i];
    sum += errors[i];
  }
  result.rmse = std::sqrt(sum_sq / n);
  result.mean = sum / n;
  result.max = *std::max_element(errors.begin(), errors.end());
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  result.median = n % 2 == 1 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  result.path_length = PathLength(reference_positions);
  return result;
}

}  // namespace mgso::eval
