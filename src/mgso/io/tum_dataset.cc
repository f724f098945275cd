#include "mgso/io/tum_dataset.h"

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include "mgso/io/config.h"
#include "mgso/io/dataset_files.h"
#include "mgso/io/image_sequence_dataset.h"
#include "mgso/io/pose_association.h"
#include "mgso/io/text_lines.h"
#include "mgso/io/trajectory.h"
#include "mgso/util/error.h"

namespace mgso::io {
namespace {

constexpr int kTumWidth = 640;
constexpr int kTumHeight = 480;

struct ListedImage {
  double timestamp = 0.0;
  std::filesystem::path path;
};

// rgb.txt / depth.txt: "timestamp path" lines; every listed file must exist.
std::vector<ListedImage> ReadImageList(const std::filesystem::path& folder,
                                       const std::filesystem::path& list_path) {
  const std::string source = list_path.string();
  std::vector<ListedImage> images;
  for (const TextLine& line : SplitDataLines(ReadTextFile(list_path))) {
    const std::vector<std::string> tokens = SplitTokens(line.text);
    if (tokens.size() != 2) {
      throw InputError(
          source, line.number,
          "expected 'timestamp path', got " + std::to_string(tokens.size()) + " values");
    }
    const double t = ParseNumber(tokens[0], source, line.number);
    if (!images.empty())
      RequireIncreasingTimestamp(images.back().timestamp, t, source, line.number);
    const std::filesystem::path path = folder / tokens[1];
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      throw InputError(source, line.number, "image '" + path.string() + "' does not exist");
    }
    images.push_back({t, path});
  }
  return images;
}

std::string Lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// Which of "freiburg1..3" / "fr1..3" the name contains; 0 for none, -1 for several.
int FreiburgCameraOf(std::string_view sequence_name) {
  const std::string name = Lower(sequence_name);
  int found = 0;
  for (int camera = 1; camera <= 3; ++camera) {
    const std::string digit = std::to_string(camera);
    for (const std::string& key : {"freiburg" + digit, "fr" + digit}) {
      std::size_t at = name.find(key);
      while (at != std::string::npos) {
        // "fr1" must not be the start of "fr10".
        const std::size_t after = at + key.size();
        if (after >= name.size() || !std::isdigit(static_cast<unsigned char>(name[after]))) {
          if (found != 0 && found != camera) return -1;
          found = camera;
          break;
        }
        at = name.find(key, at + 1);
      }
    }
  }
  return found;
}

}  // namespace

std::optional<CameraCalibration> TumCalibrationForName(std::string_view sequence_name) {
  // https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats#intrinsic_camera_calibration
  // (fx fy cx cy d0..d4, d4 being OpenCV's k3).
  static constexpr double kFr1[9] = {517.3,   516.5,   318.6,  255.3, 0.2624,
                                     -0.9531, -0.0054, 0.0026, 1.1633};
  static constexpr double kFr2[9] = {520.9,   521.0,   325.1,   249.7, 0.2312,
                                     -0.7849, -0.0033, -0.0001, 0.9172};
  static constexpr double kFr3[4] = {535.4, 539.2, 320.1, 247.6};
  CameraCalibration calibration;
  calibration.input.width = kTumWidth;
  calibration.input.height = kTumHeight;
  switch (FreiburgCameraOf(sequence_name)) {
    case 1:
      calibration.input.model = *MakeCameraModel(RadTanModel<double>::kName, kFr1);
      calibration.output = UndistortSpec::Crop(kTumWidth, kTumHeight);
      return calibration;
    case 2:
      calibration.input.model = *MakeCameraModel(RadTanModel<double>::kName, kFr2);
      calibration.output = UndistortSpec::Crop(kTumWidth, kTumHeight);
      return calibration;
    case 3:
      calibration.input.model = *MakeCameraModel(PinholeModel<double>::kName, kFr3);
      calibration.output = UndistortSpec::None(kTumWidth, kTumHeight);
      return calibration;
    default:
      return std::nullopt;
  }
}

std::unique_ptr<Dataset> OpenTumDataset(const std::filesystem::path& folder,
                                        const DatasetOptions& options) {
  const std::filesystem::path rgb_list = folder / "rgb.txt";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(rgb_list, ec)) {
    throw InputError(rgb_list.string(),
                     "does not exist (a TUM RGB-D sequence lists its images "
                     "there)");
  }
  SequenceInfo info;
  info.format = "tum";
  info.name = SequenceName(folder);
  info.path = folder;
  info.fps = options.fps > 0 ? options.fps : kTumFps;
  if (std::optional<CalibrationFile> file = FindCalibrationFile(folder, options)) {
    info.calibration = file->calibration;
    info.calibration_source = file->source;
  } else if (std::optional<CameraCalibration> published = TumCalibrationForName(info.name)) {
    info.calibration = *published;
    info.calibration_source = "TUM RGB-D published calibration for '" + info.name + "'";
  } else {
    throw InputError(folder.string(),
                     "cannot tell the TUM camera: the folder name contains none (or several) of "
                     "freiburg1/fr1, freiburg2/fr2, freiburg3/fr3, and there is no camera.txt; "
                     "rename the folder or pass a calibration file (--calib camera.txt)");
  }

  const std::vector<ListedImage> images = ReadImageList(folder, rgb_list);
  if (images.empty()) throw InputError(rgb_list.string(), "lists no images");
  std::vector<double> timestamps;
  timestamps.reserve(images.size());
  for (const ListedImage& image : images) timestamps.push_back(image.timestamp);

  std::vector<TimedPose> ground_truth = ReadOverrideOrTumGroundTruth(
      options.ground_truth, folder / "groundtruth.txt", &info.ground_truth_source);
  const std::vector<std::optional<SE3d>> poses =
      AssociatePoses(ground_truth, timestamps, options.gt_tolerance_s, PoseAssociation::kNearest);

  std::vector<ListedImage> depth_images;
  if (std::filesystem::is_regular_file(folder / "depth.txt", ec)) {
    depth_images = ReadImageList(folder, folder / "depth.txt");
    info.depth_scale = kTumDepthScale;
  }
  std::vector<double> depth_times;
  depth_times.reserve(depth_images.size());
  for (const ListedImage& depth : depth_images) depth_times.push_back(depth.timestamp);

  std::vector<ImageEntry> entries;
  for (std::size_t i = 0; i < images.size(); ++i) {
    ImageEntry entry;
    entry.timestamp = images[i].timestamp;
    entry.image = images[i].path.string();
    entry.world_from_cam = poses[i];
    if (const auto nearest =
            FindNearestTimestamp(depth_times, images[i].timestamp, options.gt_tolerance_s)) {
      entry.depth = depth_images[*nearest].path;
    }
    entries.push_back(std::move(entry));
  }
  return std::make_unique<ImageSequenceDataset>(std::move(info), std::move(entries),
                                                std::move(ground_truth));
}

}  // namespace mgso::io
