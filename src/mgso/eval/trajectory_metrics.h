#pragma once
// Trajectory accuracy: association of estimated and reference poses by timestamp, Umeyama
// alignment (Sim3 for monocular runs, SE3, or none), the absolute trajectory error (ATE) of
// the camera positions and the relative pose error (RPE), as the evo tool defines them
// (evo_ape / evo_rpe with -a, --correct_scale for Sim3). docs/eval.md states the formulas.
//
//   ATE:  e_i = |S·p_i − q_i|                                   (metres)
//   RPE:  E_ij = (Q_i⁻¹ Q_j)⁻¹ (P'_i⁻¹ P'_j),  P' = S·P  (the aligned estimate)
//         translation |trans(E_ij)| (metres), rotation |angle(rot(E_ij))| (degrees)
//
// with p_i, P_i the estimated positions / poses (world_from_cam), q_i, Q_i the reference's
// and S the alignment (reference ≈ S · estimate).

#include <optional>
#include <string>
#include <vector>

#include "mgso/geometry/umeyama.h"
#include "mgso/io/dataset.h"

namespace mgso::eval {

struct PosePair {
  double timestamp = 0.0;  // the estimated pose's
  SE3d estimated;          // world_from_cam
  SE3d reference;
};

// Each estimated pose is matched to the reference pose nearest in time, if within
// max_difference seconds (evo's "associate"); each reference pose is used at most once.
// Both lists must be sorted by time.
std::vector<PosePair> AssociateByTimestamp(const std::vector<io::TimedPose>& estimated,
                                           const std::vector<io::TimedPose>& reference,
                                           double max_difference);

// The statistics evo reports for an error array (numpy semantics: std is the population
// standard deviation, the median of an even count is the mean of the two middle values).
struct ErrorStatistics {
  int count = 0;
  double rmse = 0.0;  // sqrt(mean e²)
  double mean = 0.0;
  double median = 0.0;
  double std = 0.0;
  double min = 0.0;
  double max = 0.0;
};

// All zeros (count 0) for an empty array.
ErrorStatistics ComputeErrorStatistics(const std::vector<double>& errors);

struct AteResult {
  int num_poses = 0;
  Sim3d alignment;    // reference ≈ alignment · estimated (positions)
  double rmse = 0.0;  // metres
  double mean = 0.0;
  double median = 0.0;
  double max = 0.0;
  double min = 0.0;
  double std = 0.0;
  double path_length = 0.0;    // of the associated reference positions, metres
  std::vector<double> errors;  // [num_poses] e_i per pair, metres
};

// ATE of the positions after alignment; nullopt when fewer than 3 poses are associated or
// the alignment is degenerate (collinear positions).
std::optional<AteResult> ComputeAte(const std::vector<PosePair>& pairs, AlignmentType alignment);

// Path length of a sequence of positions.
double PathLength(const std::vector<Vec3d>& positions);

// How RPE picks its pose pairs (i, j) among the associated poses, i < j:
//   kFrames  (evo, --delta_unit f): j = i + delta;
//   kSeconds (TUM's evaluate_rpe.py): j the pose whose timestamp is nearest t_i + delta,
//            kept when within 10 % of delta of it (evo's rel_delta_tol).
// all_pairs: every i (evo --all_pairs, TUM's script); otherwise consecutive,
// non-overlapping pairs (evo's default: i = 0, d, 2d, ... for frames; for seconds the
// next pair starts where the last one ended).
enum class DeltaUnit { kFrames, kSeconds };

struct RpeOptions {
  double delta = 1.0;  // frames (an integer ≥ 1) or seconds (> 0)
  DeltaUnit unit = DeltaUnit::kFrames;
  bool all_pairs = false;
};

struct RpeResult {
  ErrorStatistics translation;              // metres
  ErrorStatistics rotation_deg;             // degrees
  std::vector<double> translation_errors;   // [pairs]
  std::vector<double> rotation_errors_deg;  // [pairs]
  std::vector<double> timestamps;           // [pairs] the second pose's (evo's delta_ids)
};

// The pose pairs' indices into `pairs` (sorted by time).
std::vector<std::pair<int, int>> RpePairIndices(const std::vector<PosePair>& pairs,
                                                const RpeOptions& options);

// RPE of the estimate after `alignment` (only its scale changes the result: the rotation
// and translation cancel in relative poses). nullopt when no pose pair fits the delta.
std::optional<RpeResult> ComputeRpe(const std::vector<PosePair>& pairs, const Sim3d& alignment,
                                    const RpeOptions& options);

}  // namespace mgso::eval
