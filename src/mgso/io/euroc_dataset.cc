#include "mgso/io/euroc_dataset.h"

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include "mgso/io/config.h"
#include "mgso/io/dataset_files.h"
#include "mgso/io/euroc_files.h"
#include "mgso/io/image_sequence_dataset.h"
#include "mgso/io/pose_association.h"
#include "mgso/io/text_lines.h"
#include "mgso/util/error.h"

namespace mgso::io {
namespace {

struct CamImage {
  double timestamp = 0.0;  // seconds
  std::filesystem::path path;
};

std::vector<CamImage> ReadCamCsv(const std::filesystem::path& cam_folder) {
  const std::filesystem::path csv = cam_folder / "data.csv";
  const std::string source = csv.string();
  std::vector<CamImage> images;
  for (const TextLine& line : SplitDataLines(ReadTextFile(csv))) {
    const std::vector<std::string> tokens = SplitTokens(line.text, /*comma_separated=*/true);
    if (tokens.size() != 2) {
      throw InputError(
          source, line.number,
          "expected 'timestamp_ns,filename', got " + std::to_string(tokens.size()) + " values");
    }
    const double t = NanosecondsToSeconds(ParseNanoseconds(tokens[0], source, line.number));
    if (!images.empty())
      RequireIncreasingTimestamp(images.back().timestamp, t, source, line.number);
    const std::filesystem::path path = cam_folder / "data" / tokens[1];
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      throw InputError(source, line.number, "image '" + path.string() + "' does not exist");
    }
    images.push_back({t, path});
  }
  if (images.empty()) throw InputError(source, "lists no images");
  return images;
}

bool MatchesGroundTruthName(const std::filesystem::path& path) {
  std::string name = path.filename().string();
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (name.size() < 4 || name.substr(name.size() - 4) != ".txt") return false;
  const std::size_t gt = name.find("gt");
  return gt != std::string::npos && name.find("cam", gt + 2) != std::string::npos;
}

// First and last timestamps (s) of a pose CSV, from its first and last data lines only.
std::pair<double, double> PoseCsvTimeRange(const std::filesystem::path& path) {
  const std::vector<TextLine> lines = SplitDataLines(ReadTextFile(path));
  if (lines.empty()) throw InputError(path.string(), "ground-truth file has no poses");
  const auto time_of = [&](const TextLine& line) {
    const auto tokens = SplitTokens(line.text, /*comma_separated=*/true);
    // (A line of separators only has no tokens: found by the euroc_csv fuzz target.)
    if (tokens.empty()) throw InputError(path.string(), line.number, "expected a timestamp");
    return NanosecondsToSeconds(ParseNanoseconds(tokens[0], path.string(), line.number));
  };
  return {time_of(lines.front()), time_of(lines.back())};
}

// The root-level cam0 ground-truth file that covers the images best (see the header).
std::optional<std::filesystem::path> FindCamGroundTruth(const std::filesystem::path& root,
                                                        const std::vector<double>& times,
                                                        double tolerance) {
  std::vector<std::filesystem::path> candidates;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(root, ec)) {
    if (entry.is_regular_file(ec) && MatchesGroundTruthName(entry.path())) {
      candidates.push_back(entry.path());
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::optional<std::filesystem::path> best;
  std::ptrdiff_t best_covered = -1;
  double best_outside = 0.0;
  for (const auto& candidate : candidates) {
    const std::pair<double, double> range = PoseCsvTimeRange(candidate);
    const double first = range.first;
    const double last = range.second;
    const auto covered = std::count_if(times.begin(), times.end(), [&](double t) {
      return t >= first - tolerance && t <= last + tolerance;
    });
    const double outside =
        std::max(0.0, times.front() - first) + std::max(0.0, last - times.back());
    if (covered > best_covered || (covered == best_covered && outside < best_outside)) {
      best = candidate;
      best_covered = covered;
      best_outside = outside;
    }
  }
  return best;
}

}  // namespace

std::unique_ptr<Dataset> OpenEurocDataset(const std::filesystem::path& path,
                                          const DatasetOptions& options) {
  std::error_code ec;
  std::filesystem::path root = path;
  std::filesystem::path mav0 = path / "mav0";
  if (!std::filesystem::is_directory(mav0, ec)) {
    if (!std::filesystem::is_directory(path / "cam0", ec)) {
      throw InputError(path.string(), "is not a EuRoC sequence: it has neither mav0/ nor cam0/");
    }
    mav0 = path;
    root = NormalizedPath(path).parent_path();
  }
  const std::filesystem::path cam0 = mav0 / "cam0";

  SequenceInfo info;
  info.format = "euroc";
  info.name = SequenceName(root);
  info.path = path;

  const EurocCameraSensor sensor = ReadEurocCameraSensor(cam0 / "sensor.yaml");
  if (std::optional<CalibrationFile> file = FindCalibrationFile(root, options)) {
    info.calibration = file->calibration;
    info.calibration_source = file->source;
  } else {
    info.calibration.input = sensor.camera;
    info.calibration.output = UndistortSpec::Crop(sensor.camera.width, sensor.camera.height);
    info.calibration_source = (cam0 / "sensor.yaml").string();
  }

  const std::vector<CamImage> images = ReadCamCsv(cam0);
  std::vector<double> timestamps;
  timestamps.reserve(images.size());
  for (const CamImage& image : images) timestamps.push_back(image.timestamp);
  info.fps = options.fps > 0 ? options.fps : sensor.rate_hz.value_or(MeasuredFps(timestamps, 20.0));

  std::vector<TimedPose> ground_truth;
  const std::filesystem::path state_folder = mav0 / "state_groundtruth_estimate0";
  if (!options.ground_truth.empty()) {
    ground_truth = ReadGroundTruthFile(options.ground_truth);
    info.ground_truth_source = options.ground_truth;
  } else if (std::filesystem::is_regular_file(state_folder / "data.csv", ec)) {
    ground_truth = ReadEurocPoseCsv(state_folder / "data.csv");
    info.ground_truth_source = (state_folder / "data.csv").string();
    // The estimate is of its own sensor frame S' (the body in the released data, T_BS' = I):
    // world_from_cam = world_from_S' · S'_from_body · body_from_cam.
    SE3d gt_sensor_from_cam = sensor.body_from_cam;
    if (std::filesystem::is_regular_file(state_folder / "sensor.yaml", ec)) {
      gt_sensor_from_cam =
          ReadEurocSensorExtrinsics(state_folder / "sensor.yaml").Inverse() * sensor.body_from_cam;
    }
    for (TimedPose& pose : ground_truth)
      pose.world_from_cam = pose.world_from_cam * gt_sensor_from_cam;
  } else if (const auto file = FindCamGroundTruth(root, timestamps, options.gt_tolerance_s)) {
    ground_truth = ReadEurocPoseCsv(*file);
    info.ground_truth_source = file->string();
  }
  const std::vector<std::optional<SE3d>> poses = AssociatePoses(
      ground_truth, timestamps, options.gt_tolerance_s, PoseAssociation::kInterpolate);

  std::vector<ImageEntry> entries;
  for (std::size_t i = 0; i < images.size(); ++i) {
    ImageEntry entry;
    entry.timestamp = timestamps[i];
    entry.image = images[i].path.string();
    entry.world_from_cam = poses[i];
    entries.push_back(std::move(entry));
  }
  return std::make_unique<ImageSequenceDataset>(std::move(info), std::move(entries),
                                                std::move(ground_truth));
}

}  // namespace mgso::io
