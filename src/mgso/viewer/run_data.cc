#include "mgso/viewer/run_data.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>

#include "mgso/camera/undistorter.h"
#include "mgso/eval/render_evaluation.h"
#include "mgso/eval/trajectory_metrics.h"
#include "mgso/io/config.h"
#include "mgso/io/open_dataset.h"
#include "mgso/io/trajectory.h"
#include "mgso/splat/renderer.h"
#include "mgso/splat/splat_ply.h"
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
  const json& c = metrics["camera"];
  try {
    PinholeCamera camera;
    camera.width = c.at("width").get<int>();
    camera.height = c.at("height").get<int>();
    camera.fx = c.at("fx").get<double>();
    camera.fy = c.at("fy").get<double>();
    camera.cx = c.at("cx").get<double>();
    camera.cy = c.at("cy").get<double>();
    camera.Validate(source.string() + " camera");
    return camera;
  } catch (const json::exception& e) {
    throw InputError(source.string(), std::string("malformed \"camera\": ") + e.what());
  }
}

}  // namespace

InputFrames::InputFrames(const fs::path& dataset, const io::DatasetOptions& options)
    : dataset_(io::OpenDataset(dataset, options)), gt_tolerance_s_(options.gt_tolerance_s) {
  const io::SequenceInfo& info = dataset_->info();
  undistorter_ = std::make_unique<Undistorter>(
      info.calibration.input, info.calibration.output, Undistorter::Options{},
      info.calibration_source.empty() ? info.path.string() : info.calibration_source);
  const int size = dataset_->size().value_or(0);
  for (int i = 0; i < size; ++i) {
    if (const std::optional<io::FrameMetadata> meta = dataset_->PeekFrame(i)) {
      index_by_time_.emplace_back(meta->timestamp, i);
    }
  }
  std::sort(index_by_time_.begin(), index_by_time_.end());
}

InputFrames::~InputFrames() = default;

const PinholeCamera& InputFrames::camera() const { return undistorter_->output(); }

std::optional<ImageRgb8> InputFrames::FrameAt(double timestamp) {
  auto it = std::lower_bound(index_by_time_.begin(), index_by_time_.end(),
                             std::make_pair(timestamp - 1e-3, -1));
  if (it == index_by_time_.end() || std::abs(it->first - timestamp) > 1e-3) return std::nullopt;
  std::lock_guard lock(mutex_);
  const io::Frame frame = dataset_->ReadFrame(it->second);
  return undistorter_->Undistort(frame.rgb);
}

std::unique_ptr<InputFrames> OpenRunDataset(const fs::path& dir, std::string* why_not) {
  try {
    const fs::path metrics_path = dir / "metrics.json";
    if (!fs::exists(metrics_path)) {
      *why_not = "the run has no metrics.json";
      return nullptr;
    }
    const json metrics = json::parse(io::ReadTextFile(metrics_path), nullptr, false);
    if (!metrics.is_object() || !metrics.contains("dataset") || !metrics["dataset"].is_string()) {
      *why_not = "metrics.json names no dataset";
      return nullptr;
    }
    const fs::path dataset = metrics["dataset"].get<std::string>();
    io::DatasetOptions options;
    if (fs::exists(dir / "config.yaml")) {
      io::ApplyOptionsYamlSubtree(io::ReadTextFile(dir / "config.yaml", kMaxSettingsFileBytes),
                                  (dir / "config.yaml").string(), "dataset.", options);
    }
    return std::make_unique<InputFrames>(dataset, options);
  } catch (const InputError& e) {
    *why_not = e.what();
    return nullptr;
  }
}

void CheckRunFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "is not a run folder");
  if (!fs::exists(dir / "trajectory.txt") && !fs::exists(dir / "map.ply")) {
    throw InputError(dir.string(), "has no trajectory.txt or map.ply: not an mgso run folder");
  }
}

RunData LoadRunFolder(const fs::path& dir, InputFrames* frames) {
  CheckRunFolder(dir);
  RunData run;
  run.dir = dir;
  run.title = fs::absolute(dir).lexically_normal().filename().string();
  if (run.title.empty())
    run.title = fs::absolute(dir).lexically_normal().parent_path().filename().string();
  json metrics = json::object();
  if (fs::exists(dir / "metrics.json")) {
    run.metrics_json = io::ReadTextFile(dir / "metrics.json");
    metrics = json::parse(run.metrics_json, nullptr, false);
    if (metrics.is_discarded() || !metrics.is_object()) {
      throw InputError((dir / "metrics.json").string(), "is not a JSON object");
    }
    run.camera = CameraFromMetrics(metrics, dir / "metrics.json");
    if (metrics.contains("map_segment") && metrics["map_segment"].is_number_integer()) {
      run.map_segment = metrics["map_segment"].get<int>();
    }
  }
  if (!run.camera && frames != nullptr) run.camera = frames->camera();
  const bool has_trajectory = fs::exists(dir / "trajectory.txt");
  const bool has_map = fs::exists(dir / "map.ply");
  if (has_trajectory) run.estimate = ReadPoses(dir / "trajectory.txt");
  if (fs::exists(dir / "keyframes.txt")) run.keyframes = ReadPoses(dir / "keyframes.txt");
  if (fs::exists(dir / "points.ply")) run.points = io::ReadPointCloudPly(dir / "points.ply");
  if (has_map)
    run.map = std::make_shared<const splat::Gaussians>(splat::ReadSplatPly(dir / "map.ply"));
  if (frames != nullptr) {
    run.ground_truth = AlignGroundTruth(frames->ground_truth(), run.estimate, run.map_segment,
                                        frames->gt_tolerance_s());
  }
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

json CameraJson(const std::optional<PinholeCamera>& camera) {
  if (!camera) return nullptr;
  return {{"width", camera->width}, {"height", camera->height}, {"fx", camera->fx},
          {"fy", camera->fy},       {"cx", camera->cx},         {"cy", camera->cy}};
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
