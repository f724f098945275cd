#pragma once
// Evaluation of a whole trajectory file against ground truth (`mgso eval ate|rpe`, the
// report): association, per-segment alignment, ATE
// and RPE combined over the segments, and errors that name the file for bad input.
//
// Segments: MGSO's trajectory.txt has a '# segment k' comment line wherever monocular
// tracking was lost and re-initialized; each segment has its own world frame and scale.
// With per_segment (the default) each segment is aligned to the ground truth on its own, as
// system::AddTrajectoryMetrics does, and the statistics are over the errors of every
// evaluated pose (so the combined RMSE is sqrt(Σ n_k rmse_k² / Σ n_k)). A file without
// segment lines is one segment. A segment with fewer than 3 associated poses (or collinear
// positions) cannot be aligned: it is skipped and listed.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mgso/eval/trajectory_metrics.h"
#include "mgso/io/dataset.h"
#include "mgso/io/trajectory.h"

namespace mgso::eval {

// The segmented trajectory files are read and written by io/trajectory.h.
using io::SegmentedTrajectory;
using io::TrajectorySegment;

// The reference trajectory at `path`: a TUM or EuRoC CSV file, or a dataset folder whose
// ground truth is taken (any format OpenDataset reads). *source receives the file the poses
// came from. InputError if there are none.
std::vector<io::TimedPose> ReadReferenceTrajectory(const std::filesystem::path& path,
                                                   std::string* source);

struct TrajectoryEvalOptions {
  std::string alignment = "sim3";       // sim3 (monocular), se3, none
  double max_time_difference_s = 0.02;  // association tolerance (TUM's associate.py)
  bool per_segment = true;              // align each segment on its own
  double rpe_delta = 1.0;               // RPE pair distance
  std::string rpe_unit = "frames";      // frames (evo) or seconds (TUM's evaluate_rpe.py)
  bool rpe_all_pairs = false;           // every start pose, not consecutive pairs

  template <class V>
  void VisitFields(V&& v) {
    v("alignment", alignment);
    v("max_time_difference_s", max_time_difference_s);
    v("per_segment", per_segment);
    v("rpe_delta", rpe_delta);
    v("rpe_unit", rpe_unit);
    v("rpe_all_pairs", rpe_all_pairs);
  }
  void Validate() const;  // InputError naming "option eval.<field>"

  AlignmentType alignment_type() const;
  RpeOptions rpe() const;
};

struct SegmentEvaluation {
  int segment = 0;
  int num_estimated = 0;        // poses in the segment
  std::vector<PosePair> pairs;  // associated, in time order
  AteResult ate;
  std::optional<RpeResult> rpe;  // none when no pair fits the delta
};

struct TrajectoryEvaluation {
  std::string alignment;                    // e.g. "sim3 per segment"
  std::vector<SegmentEvaluation> segments;  // the evaluated ones
  std::vector<int> skipped_segments;        // too few associated poses, or degenerate
  int num_estimated = 0;                    // poses in the file
  int num_associated = 0;                   // with a reference pose, evaluated segments
  double path_length = 0.0;                 // reference path over the evaluated segments, m
  ErrorStatistics ate;                      // over every evaluated pose, metres
  ErrorStatistics rpe_translation;          // over every pose pair, metres
  ErrorStatistics rpe_rotation_deg;         // degrees
};

// Throws InputError naming the estimate's file when fewer than 3 of its poses are
// associated overall or no segment can be aligned, and naming reference_source when the
// reference has no poses.
TrajectoryEvaluation EvaluateTrajectory(const SegmentedTrajectory& estimate,
                                        const std::vector<io::TimedPose>& reference,
                                        const std::string& reference_source,
                                        const TrajectoryEvalOptions& options);

}  // namespace mgso::eval
