#pragma once
// Runs the odometry alone over a dataset (the `mgso odometry` command): frames are read,
// prepared and tracked in order; the result holds the trajectory, the keyframes, the final
// point cloud and the measurements for metrics.json.

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "mgso/io/dataset.h"
#include "mgso/io/point_cloud_ply.h"
#include "mgso/odometry/odometry.h"
#include "mgso/system/config.h"
#include "mgso/util/progress.h"

namespace mgso::system {

struct OdometryRunResult {
  std::vector<odometry::TrajectoryEntry> trajectory;  // every tracked frame, final poses
  std::vector<odometry::TrajectoryEntry> keyframes;
  std::vector<io::CloudPoint> points;  // world points of every keyframe
  odometry::OdometryStats stats;
  TimingStats timing;
  double wall_s = 0.0;
  double mean_frame_ms = 0.0;
  double max_frame_ms = 0.0;
  int frames_read = 0;
  int unreadable_frames = 0;
  bool interrupted = false;  // stopped by `stop` before the end of the dataset
};

// Appends a keyframe's final points to `out` in world coordinates (points.ply's rows).
void AppendWorldPoints(const odometry::KeyframeFinalEvent& event, const PinholeCamera& camera,
                       std::vector<io::CloudPoint>* out);

// Called with every keyframe's final event (its final pose and points), in order.
using KeyframeFinalCallback = std::function<void(const odometry::KeyframeFinalEvent&)>;

// deterministic: tracking and window optimization in one thread (bit-for-bit repeatable);
// otherwise the window optimization runs in its own thread. The MGSO point cloud
// (config.points) is built on the window optimization's thread. `stop` (e.g. set by a
// signal handler) ends the run after the frame being tracked; the window is then finished
// as at the end of the dataset.
OdometryRunResult RunOdometry(io::Dataset& dataset, const SystemConfig& config, bool deterministic,
                              ProgressReporter* progress,
                              const KeyframeFinalCallback& on_final = {},
                              const std::atomic<bool>* stop = nullptr);

// world_from_cam entries as TUM trajectory text (io::FormatSegmentedTrajectory), with
// "# segment k" comment lines where a new segment (own world frame and scale) begins.
std::string FormatSegmentedTrajectory(const std::vector<odometry::TrajectoryEntry>& entries);

// {name: {count, mean_ms, max_ms}} for metrics.json.
nlohmann::json TimingJson(const TimingStats& timing);

// ATE after Sim3 alignment per segment (each segment has its own scale), combined over all
// associated frames; adds ate_* fields to `metrics`. Nothing is added without ground truth.
void AddTrajectoryMetrics(const std::vector<odometry::TrajectoryEntry>& trajectory,
                          const std::vector<io::TimedPose>& ground_truth, double tolerance_s,
                          nlohmann::json* metrics);

}  // namespace mgso::system
