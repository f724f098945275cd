#include "mgso/eval/trajectory_evaluation.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "mgso/geometry/quaternion.h"
#include "mgso/io/config.h"
#include "mgso/io/dataset_files.h"
#include "mgso/io/open_dataset.h"
#include "mgso/io/text_lines.h"
#include "mgso/util/error.h"
#include "mgso/util/options.h"

namespace mgso::eval {
namespace {

std::string FormatSeconds(double s) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", s);
  return text;
}

std::optional<SegmentEvaluation> EvaluateSegment(const TrajectorySegment& segment,
                                                 const std::vector<io::TimedPose>& reference,
                                                 const TrajectoryEvalOptions& options,
                                                 int* associated) {
  SegmentEvaluation result;
  result.segment = segment.id;
  result.num_estimated = static_cast<int>(segment.poses.size());
  result.pairs = AssociateByTimestamp(segment.poses, reference, options.max_time_difference_s);
  *associated = static_cast<int>(result.pairs.size());
  std::optional<AteResult> ate = ComputeAte(result.pairs, options.alignment_type());
  if (!ate) return std::nullopt;
  result.ate = std::move(*ate);
  result.rpe = ComputeRpe(result.pairs, result.ate.alignment, options.rpe());
  return result;
}

void CombineStatistics(TrajectoryEvaluation* evaluation) {
  std::vector<double> ate;
  std::vector<double> rpe_t;
  std::vector<double> rpe_r;
  for (const SegmentEvaluation& s : evaluation->segments) {
    ate.insert(ate.end(), s.ate.errors.begin(), s.ate.errors.end());
    evaluation->path_length += s.ate.path_length;
    if (!s.rpe) continue;
    rpe_t.insert(rpe_t.end(), s.rpe->translation_errors.begin(), s.rpe->translation_errors.end());
    rpe_r.insert(rpe_r.end(), s.rpe->rotation_errors_deg.begin(), s.rpe->rotation_errors_deg.end());
  }
  evaluation->ate = ComputeErrorStatistics(ate);
  evaluation->rpe_translation = ComputeErrorStatistics(rpe_t);
  evaluation->rpe_rotation_deg = ComputeErrorStatistics(rpe_r);
}

}  // namespace

std::vector<io::TimedPose> ReadReferenceTrajectory(const std::filesystem::path& path,
                                                   std::string* source) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    const std::unique_ptr<io::Dataset> dataset = io::OpenDataset(path, io::DatasetOptions{});
    if (dataset->ground_truth().empty()) {
      throw InputError(path.string(), "the dataset has no ground-truth trajectory");
    }
    *source = dataset->info().ground_truth_source;
    return dataset->ground_truth();
  }
  if (!std::filesystem::exists(path, ec) && ec.value() != ELOOP) {
    throw InputError(path.string(), "no such ground-truth file or dataset folder");
  }
  *source = path.string();
  std::vector<io::TimedPose> poses = io::ReadGroundTruthFile(path);
  if (poses.empty()) throw InputError(path.string(), "the trajectory has no poses");
  return poses;
}

void TrajectoryEvalOptions::Validate() const {
  Require(alignment == "sim3" || alignment == "se3" || alignment == "none", "eval.alignment",
          "must be sim3, se3 or none");
  Require(max_time_difference_s >= 0.0 && std::isfinite(max_time_difference_s),
          "eval.max_time_difference_s", "must be a non-negative number of seconds");
  Require(rpe_unit == "frames" || rpe_unit == "seconds", "eval.rpe_unit",
          "must be frames or seconds");
  if (rpe_unit == "frames") {
    // The pair distance is an int frame count: 2^31 would wrap (and became 1).
    Require(rpe_delta >= 1.0 && rpe_delta <= std::numeric_limits<int>::max() &&
                rpe_delta == std::round(rpe_delta),
            "eval.rpe_delta", "must be a whole number of frames from 1 to 2147483647");
  } else {
    Require(rpe_delta > 0.0 && std::isfinite(rpe_delta), "eval.rpe_delta",
            "must be a positive number of seconds");
  }
}

AlignmentType TrajectoryEvalOptions::alignment_type() const {
  if (alignment == "se3") return AlignmentType::kSE3;
  if (alignment == "none") return AlignmentType::kNone;
  return AlignmentType::kSim3;
}

RpeOptions TrajectoryEvalOptions::rpe() const {
  RpeOptions rpe;
  rpe.delta = rpe_delta;
  rpe.unit = rpe_unit == "seconds" ? DeltaUnit::kSeconds : DeltaUnit::kFrames;
  rpe.all_pairs = rpe_all_pairs;
  return rpe;
}

TrajectoryEvaluation EvaluateTrajectory(const SegmentedTrajectory& estimate,
                                        const std::vector<io::TimedPose>& reference,
                                        const std::string& reference_source,
                                        const TrajectoryEvalOptions& options) {
  options.Validate();
  if (reference.empty()) throw InputError(reference_source, "the trajectory has no poses");
  std::vector<TrajectorySegment> segments = estimate.segments;
  if (!options.per_segment && segments.size() > 1) {
    segments = {{segments.front().id, estimate.AllPoses()}};
  }
  TrajectoryEvaluation evaluation;
  evaluation.alignment =
      options.alignment +
      (options.per_segment && estimate.segments.size() > 1 ? " per segment" : "");
  evaluation.num_estimated = estimate.size();
  int associated_total = 0;
  for (const TrajectorySegment& segment : segments) {
    int associated = 0;
    std::optional<SegmentEvaluation> s = EvaluateSegment(segment, reference, options, &associated);
    associated_total += associated;
    if (!s) {
      evaluation.skipped_segments.push_back(segment.id);
      continue;
    }
    evaluation.num_associated += associated;
    evaluation.segments.push_back(std::move(*s));
  }
  if (associated_total < 3) {
    throw InputError(
        estimate.source,
        "only " + std::to_string(associated_total) + " of " +
            std::to_string(evaluation.num_estimated) + " poses have a ground-truth pose within " +
            FormatSeconds(options.max_time_difference_s) + " s in " + reference_source +
            "; the evaluation needs at least 3 (are both in seconds, of the same "
            "sequence?)");
  }
  if (evaluation.segments.empty()) {
    throw InputError(estimate.source,
                     "no segment can be aligned to " + reference_source +
                         ": each has fewer than 3 associated poses or collinear positions");
  }
  CombineStatistics(&evaluation);
  return evaluation;
}

}  // namespace mgso::eval
