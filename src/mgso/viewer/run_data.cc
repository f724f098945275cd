#include "mgso/viewer/run_data.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "mgso/eval/render_evaluation.h"
#include "mgso/eval/trajectory_metrics.h"
#include "mgso/io/config.h"
#include "mgso/io/open_dataset.h"
#include "mgso/io/trajectory.h"
#include "mgso/odometry/front_end/frame_preparer.h"
#include "mgso/splat/renderer.h"
#include "mgso/splat/splat_ply.h"
#include "mgso/system/run_outputs.h"
#include "mgso/util/error.h"

namespace mgso::viewer {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {

std::vector<PoseRecord> ReadPoses(const fs::path& path) {
  std::vector<PoseRecord> poses;
  for (const io::TrajectorySegment& segment : io::ReadSegmentedTrajectory(path).segments) {
    for (const io::TimedPose& p : segment.poses) {
      poses.push_back({p.timestamp, segment.id, p.world_from_cam});
    }
  }
  return poses;
}

std::optional<PinholeCamera> CameraFromMetrics(const json& metrics, const fs::path& source) {
  if (!metrics.contains("camera") || !metrics["camera"].is_object()) return std::nullopt;
  return system::ParseCameraJson(metrics["camera"], source.string());
}

template <class T>
T MetricOr(const json& metrics, const char* key, T fallback) {
  if (!metrics.contains(key)) return fallback;
  const json& value = metrics[key];
  if constexpr (std::is_same_v<T, double>) {
    return value.is_number() ? value.get<double>() : fallback;
  } else if constexpr (std::is_same_v<T, std::string>) {
    return value.is_string() ? value.get<std::string>() : fallback;
  } else {
    return value.is_number_integer() ? value.get<T>() : fallback;
  }
}

// metrics.json into the run: as written, its camera, map segment, dataset and counts.
void ReadMetrics(const fs::path& path, RunData* run) {
  run->metrics_json = io::ReadTextFile(path);
  const json metrics = json::parse(run->metrics_json, nullptr, false);
  if (metrics.is_discarded() || !metrics.is_object()) {
    throw InputError(path.string(), "is not a JSON object");
  }
  run->camera = CameraFromMetrics(metrics, path);
  run->map_segment = MetricOr(metrics, "map_segment", 0);
  run->dataset = MetricOr(metrics, "dataset", std::string());
  run->stats.frames_read = MetricOr(metrics, "frames", 0);
  run->stats.tracked = MetricOr(metrics, "tracked_frames", 0);
  run->stats.dropped = MetricOr(metrics, "dropped_frames", 0);
  run->stats.keyframes = MetricOr(metrics, "keyframes", 0);
  run->stats.iterations = MetricOr(metrics, "mapping_iterations", 0);
  run->stats.elapsed_s = MetricOr(metrics, "stream_s", 0.0);
}

}  // namespace

InputFrames::InputFrames(const fs::path& dataset, const io::DatasetOptions& options)
    : dataset_(io::OpenDataset(dataset, options)),
      preparer_(std::make_unique<odometry::FramePreparer>(dataset_->info())),
      gt_tolerance_s_(options.gt_tolerance_s) {
  const int size = dataset_->size().value_or(0);
  for (int i = 0; i < size; ++i) {
    if (const std::optional<io::FrameMetadata> meta = dataset_->PeekFrame(i)) {
      index_by_time_.emplace_back(meta->timestamp, i);
    }
  }
  std::sort(index_by_time_.begin(), index_by_time_.end());
}

InputFrames::~InputFrames() = default;

const PinholeCamera& InputFrames::camera() const { return preparer_->camera(); }

std::optional<ImageRgb8> InputFrames::FrameAt(double timestamp) {
  auto it = std::lower_bound(index_by_time_.begin(), index_by_time_.end(),
                             std::make_pair(timestamp - 1e-3, -1));
  if (it == index_by_time_.end() || std::abs(it->first - timestamp) > 1e-3) return std::nullopt;
  std::lock_guard lock(mutex_);
  return preparer_->UndistortRgb(dataset_->ReadFrame(it->second));
}

std::unique_ptr<InputFrames> OpenRunDataset(const RunData& run, std::string* why_not) {
  if (run.dataset.empty()) {
    *why_not = fs::exists(run.dir / "metrics.json") ? "metrics.json names no dataset"
                                                    : "the run has no metrics.json";
    return nullptr;
  }
  try {
    io::DatasetOptions options;
    const fs::path config = run.dir / "config.yaml";
    if (fs::exists(config)) {
      io::ApplyOptionsYamlSubtree(io::ReadTextFile(config, kMaxSettingsFileBytes), config.string(),
                                  "dataset.", options);
    }
    return std::make_unique<InputFrames>(run.dataset, options);
  } catch (const InputError& e) {
    *why_not = e.what();
    return nullptr;
  }
}

void AddInputFrames(const InputFrames& frames, RunData* run) {
  if (!run->camera) run->camera = frames.camera();
  run->ground_truth = AlignGroundTruth(frames.ground_truth(), run->estimate, run->map_segment,
                                       frames.gt_tolerance_s());
}

RunData LoadRunFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "is not a run folder");
  const bool has_trajectory = fs::exists(dir / "trajectory.txt");
  const bool has_map = fs::exists(dir / "map.ply");
  if (!has_trajectory && !has_map) {
    throw InputError(dir.string(), "has no trajectory.txt or map.ply: not an mgso run folder");
  }
  RunData run;
  run.dir = dir;
  run.title = fs::absolute(dir).lexically_normal().filename().string();
  if (run.title.empty())
    run.title = fs::absolute(dir).lexically_normal().parent_path().filename().string();
  if (fs::exists(dir / "metrics.json")) ReadMetrics(dir / "metrics.json", &run);
  if (has_trajectory) run.estimate = ReadPoses(dir / "trajectory.txt");
  if (fs::exists(dir / "keyframes.txt")) run.keyframes = ReadPoses(dir / "keyframes.txt");
  if (fs::exists(dir / "points.ply")) run.points = io::ReadPointCloudPly(dir / "points.ply");
  if (has_map)
    run.map = std::make_shared<const splat::Gaussians>(splat::ReadSplatPly(dir / "map.ply"));
  run.stats.gaussians = run.map == nullptr ? 0 : run.map->size();
  return run;
}

std::vector<PoseRecord> AlignGroundTruth(const std::vector<io::TimedPose>& ground_truth,
                                         const std::vector<PoseRecord>& estimate, int segment,
                                         double tolerance_s) {
  if (ground_truth.empty()) return {};
  std::vector<io::TimedPose> sorted = ground_truth;
  std::sort(sorted.begin(), sorted.end(), [](const io::TimedPose& a, const io::TimedPose& b) {
    return a.timestamp < b.timestamp;
  });
  std::vector<io::TimedPose> in_segment;
  for (const PoseRecord& e : estimate) {
    if (e.segment == segment) in_segment.push_back({e.timestamp, e.world_from_cam});
  }
  // The ATE's association and alignment (reference ≈ alignment · estimate), inverted: the
  // ground truth into the map's frame.
  const std::optional<eval::AteResult> ate = eval::ComputeAte(
      eval::AssociateByTimestamp(in_segment, sorted, tolerance_s), AlignmentType::kSim3);
  if (!ate) return {};
  const Sim3d into_map = ate->alignment.Inverse();
  std::vector<PoseRecord> aligned;
  aligned.reserve(sorted.size());
  for (const io::TimedPose& p : sorted) {
    const SE3d pose(into_map.rotation() * p.world_from_cam.rotation(),
                    into_map * p.world_from_cam.translation());
    aligned.push_back({p.timestamp, segment, pose});
  }
  return aligned;
}

json PoseJson(const PoseRecord& pose) {
  const Vec3d& p = pose.world_from_cam.translation();
  const Quatd& q = pose.world_from_cam.unit_quaternion();
  return {{"t", pose.timestamp},
          {"segment", pose.segment},
          {"p", {p.x(), p.y(), p.z()}},
          {"q", {q.w(), q.x(), q.y(), q.z()}}};
}

std::string PointsBinary(const std::vector<io::CloudPoint>& points) {
  std::string out = "MGSOPTS1";
  const auto count = static_cast<std::uint32_t>(points.size());
  out.append(reinterpret_cast<const char*>(&count), 4);
  for (const io::CloudPoint& p : points) {
    char record[16];
    const float xyz[3] = {p.position.x(), p.position.y(), p.position.z()};
    std::memcpy(record, xyz, 12);
    record[12] = static_cast<char>(p.rgb[0]);
    record[13] = static_cast<char>(p.rgb[1]);
    record[14] = static_cast<char>(p.rgb[2]);
    record[15] = static_cast<char>(p.source);
    out.append(record, 16);
  }
  return out;
}

ImageRgb8 RenderView(const splat::Gaussians& map, const PinholeCamera& camera,
                     const SE3d& world_from_cam) {
  splat::RenderOptions options;
  options.num_threads = 1;
  options.raster.render_depth = false;
  splat::Renderer renderer(options);
  const splat::View view{camera, world_from_cam.Inverse()};
  return eval::QuantizeRender(renderer.Render(map, view));
}

}  // namespace mgso::viewer
