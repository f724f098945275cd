#pragma once
// What the viewer shows of a run, read from a finished run's folder (`mgso view`) or grown
// from a live run's messages: the estimated poses, the keyframes, the ground truth aligned
// to the map, the MGSO points, the map, the camera; and the encodings the HTTP API sends
// (docs/viewer_api.md).

#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "mgso/camera/pinhole_camera.h"
#include "mgso/geometry/se3.h"
#include "mgso/image/image.h"
#include "mgso/io/dataset.h"
#include "mgso/io/dataset_options.h"
#include "mgso/io/point_cloud_ply.h"
#include "mgso/splat/gaussians.h"
#include "mgso/system/live_updates.h"

namespace mgso::odometry {
class FramePreparer;
}

namespace mgso::viewer {

struct PoseRecord {
  double timestamp = 0.0;
  int segment = 0;
  SE3d world_from_cam;
};

// The input frames of a run's dataset, undistorted as they were tracked, looked up by
// timestamp; and its ground truth. Thread-safe (one frame is read at a time).
class InputFrames {
 public:
  // InputError when the dataset cannot be opened.
  InputFrames(const std::filesystem::path& dataset, const io::DatasetOptions& options);
  ~InputFrames();
  const PinholeCamera& camera() const;
  const std::vector<io::TimedPose>& ground_truth() const { return dataset_->ground_truth(); }
  double gt_tolerance_s() const { return gt_tolerance_s_; }
  // The frame whose timestamp is within 1 ms of `timestamp`, or nullopt.
  std::optional<ImageRgb8> FrameAt(double timestamp);

 private:
  std::mutex mutex_;
  std::unique_ptr<io::Dataset> dataset_;
  std::unique_ptr<odometry::FramePreparer> preparer_;  // the run's undistortion
  std::vector<std::pair<double, int>> index_by_time_;  // sorted by time
  double gt_tolerance_s_ = 0.02;
};

struct RunData {
  std::filesystem::path dir;
  std::string title;
  std::optional<PinholeCamera> camera;
  int map_segment = 0;
  std::vector<PoseRecord> estimate;             // trajectory.txt, in order
  std::vector<PoseRecord> keyframes;            // keyframes.txt
  std::vector<PoseRecord> ground_truth;         // aligned into the map segment's frame
  std::vector<io::CloudPoint> points;           // points.ply (every segment's)
  std::shared_ptr<const splat::Gaussians> map;  // map.ply; null without one
  std::string metrics_json = "{}";              // metrics.json as written
  std::string dataset;                          // metrics.json's "dataset" (may be empty)
  system::LiveStats stats;                      // the run's counts, from metrics.json
};

// Reads a finished run's folder, metrics.json once. Needs a folder with trajectory.txt or
// map.ply; every file present must parse (InputError naming it).
RunData LoadRunFolder(const std::filesystem::path& dir);

// The dataset the run was made from (run.dataset, with config.yaml's dataset options), or
// null with the reason in *why_not.
std::unique_ptr<InputFrames> OpenRunDataset(const RunData& run, std::string* why_not);
// What the run's dataset adds: the camera when metrics.json has none, and the ground truth
// aligned to the map's segment.
void AddInputFrames(const InputFrames& frames, RunData* run);

// Ground truth poses aligned (Sim(3), Umeyama over the timestamps matched within
// tolerance_s) onto the estimate's poses of `segment`; empty when fewer than 3 match or the
// match is degenerate.
std::vector<PoseRecord> AlignGroundTruth(const std::vector<io::TimedPose>& ground_truth,
                                         const std::vector<PoseRecord>& estimate, int segment,
                                         double tolerance_s);

// API encodings (docs/viewer_api.md).
nlohmann::json PoseJson(const PoseRecord& pose);
std::string PointsBinary(const std::vector<io::CloudPoint>& points);

// Our rasterizer's render of `map` from `world_from_cam` (one thread, black background).
ImageRgb8 RenderView(const splat::Gaussians& map, const PinholeCamera& camera,
                     const SE3d& world_from_cam);

}  // namespace mgso::viewer
