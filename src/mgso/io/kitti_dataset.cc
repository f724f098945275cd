#include "mgso/io/kitti_dataset.h"

#include <array>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <spdlog/spdlog.h>

#include "mgso/camera/camera_models.h"
#include "mgso/geometry/se3.h"
#include "mgso/image/image_io.h"
#include "mgso/io/config.h"
#include "mgso/io/dataset_files.h"
#include "mgso/io/image_sequence_dataset.h"
#include "mgso/io/pose_association.h"
#include "mgso/io/text_lines.h"
#include "mgso/util/error.h"

namespace mgso::io {
namespace {

constexpr int kNumCameras = 4;
// Left cameras before right ones (monocular SLAM conventionally runs on the left camera, and
// KITTI's ground truth is for the left gray camera), colour before gray.
constexpr std::array<int, kNumCameras> kCameraPreference = {2, 0, 3, 1};
constexpr int kMatrixValues = 12;
// calib.txt's rectified matrices hold exact zeros and ones where K [I | t] has them; the
// tolerance only absorbs printing round-off.
constexpr double kRectifiedTolerance = 1e-6;
// poses.txt is printed with about 7 significant digits, so R^T R is the identity to ~1e-6;
// anything far beyond that is not a rotation (a wrong column order, a scaled matrix).
constexpr double kRotationTolerance = 1e-3;

std::string ImageFolderName(int camera) { return "image_" + std::to_string(camera); }

// Short form of a number for messages (std::to_string prints fixed 6 decimals: 0.000000 for
// a small determinant error).
std::string Short(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

// The 12 numbers of a 3x4 row-major matrix on `line` (without its label, if any).
Mat34d ParseMatrix3x4(const TextLine& line, const std::string& source, std::string_view what) {
  const std::vector<double> values = ParseNumbers(line, source);
  if (values.size() != kMatrixValues) {
    throw InputError(source, line.number,
                     "expected 12 numbers (" + std::string(what) + ", 3x4 row-major), got " +
                         std::to_string(values.size()));
  }
  Mat34d m;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) m(row, col) = values[static_cast<std::size_t>(4 * row + col)];
  }
  return m;
}

struct Projection {
  Mat34d p;
  int line = 0;
};

// calib.txt: P0..P3, labelled or as the first four bare lines.
std::array<std::optional<Projection>, kNumCameras> ReadCalib(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::array<std::optional<Projection>, kNumCameras> projections;
  int bare_lines = 0;
  bool has_labels = false;
  for (const TextLine& line : SplitDataLines(ReadTextFile(path))) {
    int camera = 0;
    TextLine numbers{line.number, line.text};
    // Numbers never hold a ':', so a colon marks a label.
    const std::size_t colon = line.text.find(':');
    if (colon != std::string::npos) {
      const std::string_view label = Trim(std::string_view(line.text).substr(0, colon));
      // KITTI also lists "Tr:" (velodyne to camera 0), which monocular SLAM does not need.
      if (label.size() != 2 || label[0] != 'P' || label[1] < '0' || label[1] > '3') continue;
      camera = label[1] - '0';
      numbers.text = line.text.substr(colon + 1);
      has_labels = true;
    } else {
      camera = bare_lines++;
    }
    if (bare_lines > 0 && has_labels) {
      // Which matrix a bare line is would depend on the labelled ones around it.
      throw InputError(source, line.number,
                       "mixes labelled ('P0: ...') and bare lines of 12 numbers; use one form");
    }
    const Mat34d p = ParseMatrix3x4(numbers, source, "a projection matrix");
    // Bare lines after the fourth follow the labelled order (Tr), and are not needed.
    if (camera >= kNumCameras) continue;
    if (projections[static_cast<std::size_t>(camera)]) {
      throw InputError(source, line.number,
                       "P" + std::to_string(camera) + " is given twice (first on line " +
                           std::to_string(projections[static_cast<std::size_t>(camera)]->line) +
                           ")");
    }
    projections[static_cast<std::size_t>(camera)] = Projection{p, line.number};
  }
  return projections;
}

struct RectifiedCamera {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  Vec3d cam_from_cam0 = Vec3d::Zero();  // tk of Pk = K [I | tk]
};

// Camera k of Pk, which must have the form K [I | tk] of a rectified camera.
RectifiedCamera RectifiedCameraOf(const Projection& projection, int camera,
                                  const std::string& source) {
  const Mat34d& p = projection.p;
  const std::string name = "P" + std::to_string(camera);
  if (!(p(0, 0) > 0) || !(p(1, 1) > 0)) {
    throw InputError(source, projection.line,
                     name + " has fx = " + Short(p(0, 0)) + " and fy = " + Short(p(1, 1)) +
                         "; both must be positive focal lengths");
  }
  // A general projection matrix would need a rotation between the cameras, which the
  // pinhole passed through undistorted cannot express.
  const double skew_tolerance = kRectifiedTolerance * p(0, 0);
  if (std::abs(p(0, 1)) > skew_tolerance || std::abs(p(1, 0)) > kRectifiedTolerance ||
      std::abs(p(2, 0)) > kRectifiedTolerance || std::abs(p(2, 1)) > kRectifiedTolerance ||
      std::abs(p(2, 2) - 1.0) > kRectifiedTolerance) {
    throw InputError(source, projection.line,
                     name +
                         " is not a rectified camera's K [I | t] (expected 'fx 0 cx tx  0 fy "
                         "cy ty  0 0 1 tz')");
  }
  RectifiedCamera result;
  result.fx = p(0, 0);
  result.fy = p(1, 1);
  result.cx = p(0, 2);
  result.cy = p(1, 2);
  Mat3d k = Mat3d::Identity();
  k(0, 0) = result.fx;
  k(1, 1) = result.fy;
  k(0, 2) = result.cx;
  k(1, 2) = result.cy;
  result.cam_from_cam0 = k.inverse() * p.col(3);
  return result;
}

// Camera k's entry of calib.txt, which must exist and hold Pk.
RectifiedCamera ReadRectifiedCamera(const std::filesystem::path& calib, int camera,
                                    const std::string& why) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(calib, ec)) {
    throw InputError(calib.string(), "does not exist; " + why);
  }
  const auto projections = ReadCalib(calib);
  const std::optional<Projection>& projection = projections[static_cast<std::size_t>(camera)];
  if (!projection) {
    throw InputError(calib.string(), "has no P" + std::to_string(camera) + ", the camera of " +
                                         ImageFolderName(camera) + "/ (the images read)");
  }
  return RectifiedCameraOf(*projection, camera, calib.string());
}

// times.txt: one timestamp per image.
std::vector<double> ReadTimes(const std::filesystem::path& path, std::size_t num_images,
                              const std::string& images_source) {
  const std::string source = path.string();
  const std::vector<TextLine> lines = SplitDataLines(ReadTextFile(path));
  if (lines.size() != num_images) {
    throw InputError(source, "has " + std::to_string(lines.size()) + " timestamps for " +
                                 std::to_string(num_images) + " images in " + images_source +
                                 " (one timestamp in seconds per image)");
  }
  std::vector<double> times;
  times.reserve(lines.size());
  for (const TextLine& line : lines) {
    const std::vector<std::string> tokens = SplitTokens(line.text);
    if (tokens.size() != 1) {
      throw InputError(
          source, line.number,
          "expected one timestamp in seconds, got " + std::to_string(tokens.size()) + " values");
    }
    const double t = ParseNumber(tokens.front(), source, line.number);
    if (!times.empty()) RequireIncreasingTimestamp(times.back(), t, source, line.number);
    times.push_back(t);
  }
  return times;
}

// poses.txt: one world_from_cam0 per image.
std::vector<SE3d> ReadPoses(const std::filesystem::path& path, std::size_t num_images,
                            const std::string& images_source) {
  const std::string source = path.string();
  const std::vector<TextLine> lines = SplitDataLines(ReadTextFile(path));
  if (lines.size() != num_images) {
    throw InputError(source, "has " + std::to_string(lines.size()) + " poses for " +
                                 std::to_string(num_images) + " images in " + images_source +
                                 " (one 3x4 [R | t] line per image)");
  }
  std::vector<SE3d> poses;
  poses.reserve(lines.size());
  for (const TextLine& line : lines) {
    const Mat34d m = ParseMatrix3x4(line, source, "a pose [R | t]");
    const Mat3d r = m.leftCols<3>();
    const double det = r.determinant();
    const double orthonormality = (r.transpose() * r - Mat3d::Identity()).cwiseAbs().maxCoeff();
    if (std::abs(det - 1.0) > kRotationTolerance || orthonormality > kRotationTolerance) {
      throw InputError(source, line.number,
                       "the left 3x3 block is not a rotation (determinant " + Short(det) +
                           ", |R^T R - I| up to " + Short(orthonormality) + ")");
    }
    // FromMatrix3x4 projects R to the nearest rotation, removing the printing round-off.
    poses.push_back(SE3d::FromMatrix3x4(m));
  }
  return poses;
}

}  // namespace

bool LooksLikeKittiFolder(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(folder / "calib.txt", ec)) return false;
  for (int camera = 0; camera < kNumCameras; ++camera) {
    if (std::filesystem::is_directory(folder / ImageFolderName(camera), ec)) return true;
  }
  return false;
}

std::unique_ptr<Dataset> OpenKittiDataset(const std::filesystem::path& folder,
                                          const DatasetOptions& options) {
  std::error_code ec;
  SequenceInfo info;
  info.format = "kitti";
  info.name = SequenceName(folder);
  info.path = folder;

  int camera = -1;
  for (int candidate : kCameraPreference) {
    if (std::filesystem::is_directory(folder / ImageFolderName(candidate), ec)) {
      camera = candidate;
      break;
    }
  }
  if (camera < 0) {
    throw InputError(folder.string(),
                     "is not a KITTI sequence: it has none of image_0/ .. image_3/");
  }
  const std::filesystem::path images_folder = folder / ImageFolderName(camera);
  const std::string images_source = images_folder.string();
  const std::vector<std::filesystem::path> images = ListImageFiles(images_folder);
  if (images.empty()) throw InputError(images_source, "holds no images");

  const std::filesystem::path calib = folder / "calib.txt";
  std::optional<RectifiedCamera> rectified;
  if (std::optional<CalibrationFile> file = FindCalibrationFile(folder, options)) {
    info.calibration = file->calibration;
    info.calibration_source = file->source;
  } else {
    rectified = ReadRectifiedCamera(
        calib, camera,
        "a KITTI sequence needs its projection matrices there (or pass a DSO camera.txt with "
        "--calib FILE)");
    // calib.txt has no image size: the images have it.
    const ImageRgb8 first = ReadImageRgb(images.front());
    const std::array<double, 4> params = {rectified->fx, rectified->fy, rectified->cx,
                                          rectified->cy};
    std::optional<CameraModel> model = MakeCameraModel(PinholeModel<double>::kName, params);
    MGSO_CHECK(model.has_value(), "a pinhole takes fx, fy, cx, cy");
    info.calibration.input = Camera{*model, first.width(), first.height()};
    info.calibration.output = UndistortSpec::None(first.width(), first.height());
    info.calibration_source = calib.string() + ", P" + std::to_string(camera);
  }

  std::vector<double> timestamps;
  const std::filesystem::path times_path = folder / "times.txt";
  const bool has_times = std::filesystem::is_regular_file(times_path, ec);
  if (has_times) {
    timestamps = ReadTimes(times_path, images.size(), images_source);
  } else {
    const double fps = options.fps > 0 ? options.fps : kKittiDefaultFps;
    spdlog::warn("{} has no times.txt: frame i is taken to be at i / {} Hz", folder.string(), fps);
    timestamps.reserve(images.size());
    for (std::size_t i = 0; i < images.size(); ++i) {
      timestamps.push_back(static_cast<double>(i) / fps);
    }
  }
  if (options.fps > 0) {
    info.fps = options.fps;
  } else {
    info.fps = has_times ? MeasuredFps(timestamps, kKittiDefaultFps) : kKittiDefaultFps;
  }

  std::vector<TimedPose> ground_truth;
  std::vector<std::optional<SE3d>> poses(images.size());
  const std::filesystem::path poses_path = folder / "poses.txt";
  if (!options.ground_truth.empty()) {
    ground_truth = ReadGroundTruthFile(options.ground_truth);
    info.ground_truth_source = options.ground_truth;
    poses =
        AssociatePoses(ground_truth, timestamps, options.gt_tolerance_s, PoseAssociation::kNearest);
  } else if (std::filesystem::is_regular_file(poses_path, ec)) {
    const std::vector<SE3d> world_from_cam0 = ReadPoses(poses_path, images.size(), images_source);
    // With a calibration override calib.txt is still where camera k's offset from camera 0
    // is; camera 0 itself needs none when the file is absent.
    if (!rectified && (camera != 0 || std::filesystem::is_regular_file(calib, ec))) {
      rectified = ReadRectifiedCamera(calib, camera,
                                      "it holds where camera " + std::to_string(camera) +
                                          " is, to convert poses.txt (camera 0) to it");
    }
    const Vec3d cam_from_cam0 = rectified ? rectified->cam_from_cam0 : Vec3d::Zero();
    // The rectified cameras share their orientation: cam0_from_camk = [I | -tk].
    const SE3d cam0_from_cam(SO3d(), -cam_from_cam0);
    ground_truth.reserve(images.size());
    for (std::size_t i = 0; i < images.size(); ++i) {
      const SE3d world_from_cam = world_from_cam0[i] * cam0_from_cam;
      ground_truth.push_back({timestamps[i], world_from_cam});
      poses[i] = world_from_cam;
    }
    info.ground_truth_source = poses_path.string();
  }

  return std::make_unique<ImageSequenceDataset>(
      std::move(info), ImageEntries(images, timestamps, poses), std::move(ground_truth));
}

}  // namespace mgso::io
