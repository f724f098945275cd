#include "mgso/system/odometry_run.h"

#include <cmath>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "mgso/eval/trajectory_evaluation.h"
#include "mgso/eval/trajectory_metrics.h"
#include "mgso/io/open_dataset.h"
#include "mgso/io/trajectory.h"
#include "mgso/odometry/front_end/frame_preparer.h"
#include "mgso/util/error.h"

namespace mgso::system {

void AppendWorldPoints(const odometry::KeyframeFinalEvent& event, const PinholeCamera& camera,
                       std::vector<io::CloudPoint>* out) {
  for (const odometry::KeyframePoint& p : event.points) {
    if (!(p.idepth > 0)) continue;
    io::CloudPoint point;
    point.position =
        (event.world_from_cam * (camera.Unproject(Vec2d(p.u, p.v)) / p.idepth)).cast<float>();
    for (int c = 0; c < 3; ++c) {
      point.rgb[c] = static_cast<std::uint8_t>(std::lround(255.0f * p.rgb[c]));
    }
    point.source = static_cast<std::uint8_t>(p.source);
    point.keyframe = event.keyframe_id;
    point.confidence = p.confidence;
    out->push_back(point);
  }
}

OdometryRunResult RunOdometry(io::Dataset& dataset, const SystemConfig& config, bool deterministic,
                              ProgressReporter* progress, const KeyframeFinalCallback& on_final,
                              const std::atomic<bool>* stop) {
  config.Validate();
  const io::SequenceInfo& info = dataset.info();
  const odometry::FramePreparer preparer(info);
  const bool calibrated = preparer.photometrically_calibrated();
  const odometry::PhotometricMode mode =
      odometry::ResolvePhotometricMode(config.odometry.photometric_mode, calibrated);
  spdlog::info("odometry: {} {}x{}, photometric mode {}", info.format, preparer.camera().width,
               preparer.camera().height, odometry::PhotometricModeName(mode));
  odometry::Odometry odometry(
      config.odometry, mode, /*threaded=*/!deterministic,
      std::make_unique<densify::KeyframeDensifier>(config.points, config.odometry));

  OdometryRunResult result;
  io::RequireFirstFrameInside(dataset, config.first_frame, "first_frame");
  const int size = dataset.size().value_or(-1);
  const int end = config.last_frame < 0 ? size : std::min(size, config.last_frame);
  Stopwatch wall;
  std::vector<odometry::OdometryEvent> events;
  double total_ms = 0.0;
  for (int i = config.first_frame; end < 0 || i < end; i += config.frame_step) {
    if (stop != nullptr && stop->load()) {
      result.interrupted = true;
      break;
    }
    io::Frame frame;
    try {
      frame = dataset.ReadFrame(i);
    } catch (const InputError& e) {
      if (end < 0) break;  // end of a stream
      spdlog::warn("skipping frame {}: {}", i, e.what());
      ++result.unreadable_frames;
      continue;
    }
    ++result.frames_read;
    Stopwatch watch;
    auto prepared = std::make_shared<odometry::PreparedFrame>(preparer.Prepare(frame));
    odometry.AddFrame(std::move(prepared), &events);
    const double ms = watch.ElapsedMs();
    total_ms += ms;
    result.max_frame_ms = std::max(result.max_frame_ms, ms);
    for (const odometry::OdometryEvent& event : events) {
      if (const auto* final_event = std::get_if<odometry::KeyframeFinalEvent>(&event)) {
        AppendWorldPoints(*final_event, preparer.camera(), &result.points);
        if (on_final) on_final(*final_event);
      }
    }
    events.clear();
    if (progress != nullptr) {
      const odometry::OdometryStats s = odometry.stats();
      progress->Update(result.frames_read, "kf " + std::to_string(s.keyframes) + " | pts " +
                                               std::to_string(s.active_points) + " | seg " +
                                               std::to_string(s.segments));
    }
  }
  odometry.Finish(&events);
  for (const odometry::OdometryEvent& event : events) {
    if (const auto* final_event = std::get_if<odometry::KeyframeFinalEvent>(&event)) {
      AppendWorldPoints(*final_event, preparer.camera(), &result.points);
      if (on_final) on_final(*final_event);
    }
  }
  if (progress != nullptr) progress->Finish();
  result.trajectory = odometry.Trajectory();
  result.keyframes = odometry.KeyframeTrajectory();
  result.stats = odometry.stats();
  result.timing = odometry.timing();
  result.wall_s = wall.ElapsedSeconds();
  result.mean_frame_ms = result.frames_read > 0 ? total_ms / result.frames_read : 0.0;
  return result;
}

nlohmann::json TimingJson(const TimingStats& timing) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, entry] : timing.entries()) {
    out[name] = {{"count", entry.count}, {"mean_ms", entry.MeanMs()}, {"max_ms", entry.max_ms}};
  }
  return out;
}

io::SegmentedTrajectory ToSegmentedTrajectory(
    const std::vector<odometry::TrajectoryEntry>& entries) {
  io::SegmentedTrajectory trajectory;
  for (const odometry::TrajectoryEntry& e : entries) {
    if (trajectory.segments.empty() || trajectory.segments.back().id != e.segment) {
      trajectory.segments.push_back({e.segment, {}});
    }
    trajectory.segments.back().poses.push_back({e.timestamp, e.world_from_cam});
  }
  return trajectory;
}

std::string FormatSegmentedTrajectory(const std::vector<odometry::TrajectoryEntry>& entries) {
  return io::FormatSegmentedTrajectory(
      ToSegmentedTrajectory(entries),
      "timestamp tx ty tz qx qy qz qw (world_from_cam; each segment has its own world frame "
      "and scale)");
}

void AddTrajectoryMetrics(const std::vector<odometry::TrajectoryEntry>& trajectory,
                          const std::vector<io::TimedPose>& ground_truth, double tolerance_s,
                          nlohmann::json* metrics) {
  if (ground_truth.empty() || trajectory.empty()) return;
  // The evaluation `mgso eval ate` does: each segment Sim3-aligned on its own.
  eval::TrajectoryEvalOptions options;
  options.alignment = "sim3";
  options.per_segment = true;
  options.max_time_difference_s = tolerance_s;
  eval::TrajectoryEvaluation evaluation;
  try {
    evaluation =
        eval::EvaluateTrajectory(ToSegmentedTrajectory(trajectory), ground_truth, "", options);
  } catch (const InputError&) {
    return;  // too few poses with ground truth to align: no ATE for this run
  }
  nlohmann::json per_segment = nlohmann::json::array();
  for (const eval::SegmentEvaluation& s : evaluation.segments) {
    per_segment.push_back({{"segment", s.segment},
                           {"frames", s.ate.num_poses},
                           {"ate_rmse_m", s.ate.rmse},
                           {"path_length_m", s.ate.path_length},
                           {"scale", s.ate.alignment.scale()}});
  }
  const double rmse = evaluation.ate.rmse;
  const double path = evaluation.path_length;
  (*metrics)["ate_rmse_m"] = rmse;
  (*metrics)["ate_alignment"] = evaluation.alignment;
  (*metrics)["ate_frames"] = evaluation.ate.count;
  (*metrics)["path_length_m"] = path;
  (*metrics)["ate_percent_of_path"] = path > 0 ? 100.0 * rmse / path : 0.0;
  (*metrics)["ate_segments"] = per_segment;
}

}  // namespace mgso::system
