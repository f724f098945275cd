#include "mgso/io/dataset_files.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string_view>

#include "mgso/camera/camera_limits.h"
#include "mgso/io/config.h"
#include "mgso/io/euroc_files.h"
#include "mgso/io/text_lines.h"
#include "mgso/io/trajectory.h"
#include "mgso/util/error.h"

namespace mgso::io {

std::filesystem::path NormalizedPath(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::path absolute = std::filesystem::weakly_canonical(path, ec);
  if (ec) absolute = std::filesystem::absolute(path, ec).lexically_normal();
  while (!absolute.empty() && absolute.filename().empty() && absolute != absolute.root_path()) {
    absolute = absolute.parent_path();
  }
  return absolute;
}

std::string SequenceName(const std::filesystem::path& path) {
  return NormalizedPath(path).filename().string();
}

std::optional<CalibrationFile> FindCalibrationFile(const std::filesystem::path& folder,
                                                   const DatasetOptions& options) {
  std::error_code ec;
  if (!options.calibration.empty()) {
    if (!std::filesystem::exists(options.calibration, ec) && ec.value() != ELOOP) {
      throw InputError(options.calibration, "calibration file does not exist");
    }
    return CalibrationFile{ReadDsoCameraFile(options.calibration), options.calibration};
  }
  // Anything named camera.txt is read (and its problem reported): a symlink loop or a folder
  // there is not "no calibration".
  const std::filesystem::path beside = folder / "camera.txt";
  if (std::filesystem::exists(std::filesystem::symlink_status(beside, ec))) {
    return CalibrationFile{ReadDsoCameraFile(beside.string()), beside.string()};
  }
  return std::nullopt;
}

namespace {

// The shortest decimal that reads back as `value` (how the user would have typed it).
std::string ShortestDecimal(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

}  // namespace

std::optional<CalibrationFile> CalibrationFromOptions(const DatasetOptions& options, int width,
                                                      int height) {
  std::vector<double> params;
  std::string source;
  if (!options.intrinsics.empty()) {
    params = options.intrinsics;
    for (std::size_t i = 0; i < params.size(); ++i) {
      source += (i == 0 ? "--intrinsics " : ",") + ShortestDecimal(params[i]);
    }
  } else if (options.fov_deg > 0) {
    const double f = 0.5 * width / std::tan(0.5 * options.fov_deg * std::numbers::pi / 180.0);
    // Pixel centres at integers: the centre of a w-pixel row is at (w − 1) / 2.
    params = {f, f, 0.5 * (width - 1), 0.5 * (height - 1)};
    source = "--fov " + ShortestDecimal(options.fov_deg) + " (pinhole, f = " + ShortestDecimal(f) +
             " px, principal point at the centre)";
  } else {
    return std::nullopt;
  }
  if (const std::optional<std::string> problem =
          FocalLengthProblem(params[0], params[1], width, height)) {
    throw InputError(source, *problem);
  }
  const bool distorted = params.size() == 8;
  std::optional<CameraModel> model =
      MakeCameraModel(distorted ? "RadTan" : "Pinhole",
                      distorted ? params : std::vector<double>(params.begin(), params.begin() + 4));
  if (!model) throw InputError(source, "is not a camera (4 or 8 numbers expected)");
  CalibrationFile file;
  file.calibration.input = Camera{*model, width, height};
  file.calibration.output.mode =
      distorted ? UndistortSpec::Mode::kCrop : UndistortSpec::Mode::kNone;
  file.calibration.output.width = width;
  file.calibration.output.height = height;
  file.source = source;
  return file;
}

std::vector<TimedPose> ReadGroundTruthFile(const std::filesystem::path& path) {
  const std::string text = ReadTextFile(path);
  const std::vector<TextLine> lines = SplitDataLines(text);
  if (lines.empty()) throw InputError(path.string(), "ground-truth file has no poses");
  if (lines.front().text.find(',') != std::string::npos) {
    return ParseEurocPoseCsv(text, path.string());
  }
  return ParseTumTrajectory(text, path.string());
}

std::vector<TimedPose> ReadOverrideOrTumGroundTruth(const std::string& override_path,
                                                    const std::filesystem::path& tum_file,
                                                    std::string* source) {
  if (!override_path.empty()) {
    *source = override_path;
    return ReadGroundTruthFile(override_path);
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(tum_file, ec)) return {};
  *source = tum_file.string();
  return ReadTumTrajectory(tum_file);
}

bool IsImageFileName(const std::filesystem::path& path) {
  static constexpr std::array<std::string_view, 10> kExtensions = {
      ".png", ".jpg", ".jpeg", ".bmp", ".pgm", ".ppm", ".pnm", ".tif", ".tiff", ".webp"};
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return std::find(kExtensions.begin(), kExtensions.end(), extension) != kExtensions.end();
}

std::vector<std::filesystem::path> ListImageFiles(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    if (entry.is_regular_file(ec) && IsImageFileName(entry.path())) files.push_back(entry.path());
  }
  if (ec) throw InputError(folder.string(), "cannot be listed: " + ec.message());
  std::sort(files.begin(), files.end(),
            [](const auto& a, const auto& b) { return a.filename() < b.filename(); });
  return files;
}

double MeasuredFps(const std::vector<double>& timestamps, double fallback) {
  if (timestamps.size() < 2) return fallback;
  const double span = timestamps.back() - timestamps.front();
  return span > 0 ? static_cast<double>(timestamps.size() - 1) / span : fallback;
}

void RequireIncreasingTimestamp(double previous, double t, const std::string& source, int line) {
  if (t == previous) {
    throw InputError(source, line, "timestamp repeats the previous frame's");
  }
  if (t < previous) {
    throw InputError(source, line, "timestamp goes back in time from the previous frame's");
  }
}

void RequirePlausiblePosition(double x, double y, double z, const std::string& source, int line) {
  if (std::abs(x) <= kMaxPositionMeters && std::abs(y) <= kMaxPositionMeters &&
      std::abs(z) <= kMaxPositionMeters) {
    return;
  }
  std::ostringstream problem;
  problem << "position " << x << " " << y << " " << z << " is beyond " << kMaxPositionMeters
          << " m of the origin (a corrupt value?)";
  throw InputError(source, line, problem.str());
}

}  // namespace mgso::io
