#pragma once
// Trajectory accuracy: association of estimated and reference poses by timestamp, Umeyama
// alignment (Sim3 for monocular runs, SE3, or none) and the absolute trajectory error of the
// camera positions, as the evo tool defines it (evo_ape with -a / --correct_scale).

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

struct AteResult {
  int num_poses = 0;
  Sim3d alignment;    // reference ≈ alignment · estimated (positions)
  double rmse = 0.0;  // metres
  double mean = 0.0;
  double median = 0.0;
  double max = 0.0;
  double path_length = 0.0;  // of the associated reference positions, metres
};

// ATE of the positions after alignment; nullopt when fewer than 3 poses are associated or
// the alignment is degenerate.
std::optional<AteResult> ComputeAte(const std::vector<PosePair>& pairs, AlignmentType alignment);

// Path length of a sequence of positions.
double PathLength(const std::vector<Vec3d>& positions);

}  // namespace mgso::eval
