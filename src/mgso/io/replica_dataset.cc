#include "mgso/io/replica_dataset.h"

#include <cctype>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "mgso/io/config.h"
#include "mgso/io/dataset_files.h"
#include "mgso/io/image_sequence_dataset.h"
#include "mgso/io/pose_association.h"
#include "mgso/io/text_lines.h"
#include "mgso/util/error.h"

namespace mgso::io {
namespace {

constexpr int kReplicaWidth = 1200;
constexpr int kReplicaHeight = 680;
// traj.txt holds float-precision matrices; a rotation block further than this from
// orthonormal is not a pose.
constexpr double kRigidTolerance = 1e-3;

std::string FrameFileName(const char* prefix, int index, const char* extension) {
  char name[64];
  std::snprintf(name, sizeof(name), "%s%06d%s", prefix, index, extension);
  return name;
}

// Frame number of "frame000012.jpg" (prefix "frame", digits, .jpg/.png); -1 otherwise.
int FrameNumber(const std::string& name, std::string* extension) {
  constexpr std::string_view kPrefix = "frame";
  const std::size_t dot = name.rfind('.');
  if (name.rfind(kPrefix, 0) != 0 || dot == std::string::npos || dot == kPrefix.size()) return -1;
  const std::string digits = name.substr(kPrefix.size(), dot - kPrefix.size());
  if (digits.size() > 9) return -1;
  for (char c : digits) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return -1;
  }
  *extension = name.substr(dot);
  if (*extension != ".jpg" && *extension != ".png") return -1;
  return std::stoi(digits);
}

// The colour frames of results/, by number; numbers must run 0, 1, ... without gaps.
std::vector<std::filesystem::path> ListFrames(const std::filesystem::path& results) {
  std::map<int, std::filesystem::path> frames;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(results, ec)) {
    std::string extension;
    const int number = FrameNumber(entry.path().filename().string(), &extension);
    if (number < 0) continue;
    if (!frames.emplace(number, entry.path()).second) {
      throw InputError(entry.path().string(),
                       "frame " + std::to_string(number) + " exists as both .jpg and .png");
    }
  }
  if (ec) throw InputError(results.string(), "cannot be listed: " + ec.message());
  if (frames.empty()) {
    throw InputError(results.string(), "has no frames (expected frame000000.jpg, ...)");
  }
  std::vector<std::filesystem::path> paths;
  for (const auto& [number, path] : frames) {
    if (number != static_cast<int>(paths.size())) {
      throw InputError(
          (results / FrameFileName("frame", static_cast<int>(paths.size()), ".jpg")).string(),
          "is missing (frames must be numbered 0, 1, 2, ... without gaps; the next "
          "one found is " +
              path.filename().string() + ")");
    }
    paths.push_back(path);
  }
  return paths;
}

std::vector<SE3d> ReadReplicaTrajectory(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::vector<SE3d> poses;
  for (const TextLine& line : SplitDataLines(ReadTextFile(path))) {
    const std::vector<double> v = ParseNumbers(line, source);
    if (v.size() != 16) {
      throw InputError(source, line.number,
                       "expected the 16 numbers of a row-major 4x4 camera-to-world matrix, got " +
                           std::to_string(v.size()));
    }
    const Mat4d m = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
    const Mat3d rotation = m.topLeftCorner<3, 3>();
    if (!((rotation.transpose() * rotation - Mat3d::Identity()).norm() < kRigidTolerance) ||
        !(rotation.determinant() > 0) ||
        !((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() < kRigidTolerance)) {
      throw InputError(source, line.number,
                       "not a rigid transform (the rotation block must be orthonormal with "
                       "determinant +1 and the last row 0 0 0 1)");
    }
    poses.push_back(SE3d::FromMatrix(m));
  }
  return poses;
}

}  // namespace

CameraCalibration ReplicaDefaultCalibration() {
  static constexpr double kIntrinsics[4] = {600.0, 600.0, 599.5, 339.5};
  CameraCalibration calibration;
  calibration.input.model = *MakeCameraModel(PinholeModel<double>::kName, kIntrinsics);
  calibration.input.width = kReplicaWidth;
  calibration.input.height = kReplicaHeight;
  calibration.output = UndistortSpec::None(kReplicaWidth, kReplicaHeight);
  return calibration;
}

std::unique_ptr<Dataset> OpenReplicaDataset(const std::filesystem::path& folder,
                                            const DatasetOptions& options) {
  const std::filesystem::path results = folder / "results";
  const std::filesystem::path trajectory = folder / "traj.txt";
  std::error_code ec;
  if (!std::filesystem::is_directory(results, ec)) {
    throw InputError(results.string(),
                     "does not exist (a Replica sequence keeps its frames there)");
  }
  SequenceInfo info;
  info.format = "replica";
  info.name = SequenceName(folder);
  info.path = folder;
  info.fps = options.fps > 0 ? options.fps : kReplicaFps;
  if (std::optional<CalibrationFile> file = FindCalibrationFile(folder, options)) {
    info.calibration = file->calibration;
    info.calibration_source = file->source;
  } else {
    info.calibration = ReplicaDefaultCalibration();
    info.calibration_source = "NICE-SLAM Replica default (600 600 599.5 339.5, 1200x680)";
  }

  const std::vector<std::filesystem::path> frames = ListFrames(results);
  // Replica has no timestamps of its own: frames are rendered at the nominal rate.
  const double frame_period = 1.0 / info.fps;

  std::vector<TimedPose> ground_truth;
  std::vector<std::optional<SE3d>> poses(frames.size());
  if (!options.ground_truth.empty()) {
    ground_truth = ReadGroundTruthFile(options.ground_truth);
    info.ground_truth_source = options.ground_truth;
    std::vector<double> timestamps;
    for (std::size_t i = 0; i < frames.size(); ++i)
      timestamps.push_back(static_cast<double>(i) * frame_period);
    poses =
        AssociatePoses(ground_truth, timestamps, options.gt_tolerance_s, PoseAssociation::kNearest);
  } else {
    if (!std::filesystem::is_regular_file(trajectory, ec)) {
      throw InputError(trajectory.string(),
                       "does not exist (a Replica sequence has its camera "
                       "poses there)");
    }
    const std::vector<SE3d> trajectory_poses = ReadReplicaTrajectory(trajectory);
    if (trajectory_poses.size() < frames.size()) {
      throw InputError(trajectory.string(), "has " + std::to_string(trajectory_poses.size()) +
                                                " poses for " + std::to_string(frames.size()) +
                                                " frames in " + results.string());
    }
    for (std::size_t i = 0; i < trajectory_poses.size(); ++i) {
      ground_truth.push_back({static_cast<double>(i) * frame_period, trajectory_poses[i]});
      if (i < frames.size()) poses[i] = trajectory_poses[i];
    }
    info.ground_truth_source = trajectory.string();
  }

  std::vector<ImageEntry> entries;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ImageEntry entry;
    entry.timestamp = static_cast<double>(i) * frame_period;
    entry.image = frames[i].string();
    entry.world_from_cam = poses[i];
    const std::filesystem::path depth =
        results / FrameFileName("depth", static_cast<int>(i), ".png");
    if (std::filesystem::is_regular_file(depth, ec)) {
      entry.depth = depth;
      info.depth_scale = kReplicaDepthScale;
    }
    entries.push_back(std::move(entry));
  }
  return std::make_unique<ImageSequenceDataset>(std::move(info), std::move(entries),
                                                std::move(ground_truth));
}

}  // namespace mgso::io
