#include "mgso/io/dso_dataset.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <optional>
#include <string>
#include <vector>

#include "mgso/camera/photometric_calibration.h"
#include "mgso/image/image_io.h"
#include "mgso/io/config.h"
#include "mgso/io/dataset_files.h"
#include "mgso/io/image_sequence_dataset.h"
#include "mgso/io/pose_association.h"
#include "mgso/io/text_lines.h"
#include "mgso/io/trajectory.h"
#include "mgso/io/zip_archive.h"
#include "mgso/util/error.h"

namespace mgso::io {
namespace {

struct FrameTime {
  double timestamp = 0.0;
  std::optional<double> exposure_ms;
};

// The frame number in an image's name: the digits that end its stem ("00042.png",
// "frame_42.jpg" -> 42), or nullopt when it has none.
std::optional<long long> ImageNumber(const std::string& image_name) {
  const std::string stem = std::filesystem::path(image_name).stem().string();
  std::size_t first = stem.size();
  while (first > 0 && std::isdigit(static_cast<unsigned char>(stem[first - 1]))) --first;
  if (first == stem.size() || stem.size() - first > 18) return std::nullopt;
  return std::stoll(stem.substr(first));
}

// A line's id must name its image: one missing image and a different missing line would
// otherwise shift every later timestamp by a frame without a word. Images without a number in
// their names are matched by order alone (as DSO does).
void RequireIdMatchesImage(const std::string& id, const std::string& image_name,
                           const std::string& source, int line_number) {
  const std::optional<long long> number = ImageNumber(image_name);
  if (!number) return;
  long long value = -1;
  const auto [end, error] = std::from_chars(id.data(), id.data() + id.size(), value);
  if (error == std::errc() && end == id.data() + id.size() && value == *number) return;
  throw InputError(source, line_number,
                   "id '" + id + "' does not match the image it times, " +
                       std::filesystem::path(image_name).filename().string() +
                       " (lines pair with the sorted images one by one; is an image or a line "
                       "missing?)");
}

// times.txt: one "id timestamp [exposure_ms]" line per image, in image order, each id the
// number of its image's name.
std::vector<FrameTime> ReadTimes(const std::filesystem::path& path,
                                 const std::vector<std::string>& image_names,
                                 const std::string& images_source) {
  const std::string source = path.string();
  const std::vector<TextLine> lines = SplitDataLines(ReadTextFile(path));
  if (lines.size() != image_names.size()) {
    throw InputError(source, "has " + std::to_string(lines.size()) + " lines for " +
                                 std::to_string(image_names.size()) + " images in " +
                                 images_source +
                                 " (one 'id timestamp [exposure_ms]' line per image)");
  }
  std::vector<FrameTime> times;
  for (const TextLine& line : lines) {
    const std::vector<std::string> tokens = SplitTokens(line.text);
    if (tokens.size() != 2 && tokens.size() != 3) {
      throw InputError(source, line.number,
                       "expected 'id timestamp [exposure_ms]', got " +
                           std::to_string(tokens.size()) + " values");
    }
    RequireIdMatchesImage(tokens[0], image_names[times.size()], source, line.number);
    FrameTime time;
    time.timestamp = ParseNumber(tokens[1], source, line.number);
    if (!times.empty()) {
      RequireIncreasingTimestamp(times.back().timestamp, time.timestamp, source, line.number);
    }
    if (tokens.size() == 3) {
      const double exposure = ParseNumber(tokens[2], source, line.number);
      if (!(exposure > 0)) {
        throw InputError(source, line.number, "exposure must be positive (milliseconds)");
      }
      time.exposure_ms = exposure;
    }
    if (!times.empty() && time.exposure_ms.has_value() != times.back().exposure_ms.has_value()) {
      throw InputError(source, line.number,
                       "some lines give an exposure and some do not; give it on every line or "
                       "on none");
    }
    times.push_back(time);
  }
  return times;
}

double ReadDepthScale(const std::filesystem::path& path) {
  const std::vector<TextLine> lines = SplitDataLines(ReadTextFile(path));
  if (lines.size() != 1) throw InputError(path.string(), "expected one number (units per metre)");
  const std::vector<double> values = ParseNumbers(lines.front(), path.string());
  if (values.size() != 1 || !(values.front() > 0)) {
    throw InputError(path.string(), lines.front().number,
                     "expected one positive number (depth units per metre)");
  }
  return values.front();
}

// depth/<name>, else depth/<stem>.png; empty when neither exists.
std::filesystem::path DepthFor(const std::filesystem::path& depth_folder,
                               const std::string& image_name) {
  std::error_code ec;
  const std::filesystem::path name = std::filesystem::path(image_name).filename();
  if (std::filesystem::is_regular_file(depth_folder / name, ec)) return depth_folder / name;
  std::filesystem::path png = depth_folder / name;
  png.replace_extension(".png");
  if (std::filesystem::is_regular_file(png, ec)) return png;
  return {};
}

}  // namespace

std::unique_ptr<Dataset> OpenDsoDataset(const std::filesystem::path& folder,
                                        const DatasetOptions& options) {
  std::error_code ec;
  SequenceInfo info;
  info.format = "dso";
  info.name = SequenceName(folder);
  info.path = folder;

  if (std::optional<CalibrationFile> file = FindCalibrationFile(folder, options)) {
    info.calibration = file->calibration;
    info.calibration_source = file->source;
  } else {
    throw InputError((folder / "camera.txt").string(),
                     "does not exist; a DSO folder needs its camera calibration there (or pass "
                     "one with --calib FILE)");
  }

  // The images: a folder, or a zip archive read in place.
  const std::filesystem::path images_folder = folder / "images";
  const std::filesystem::path images_zip = folder / "images.zip";
  std::vector<std::string> image_names;  // paths, or member names of the archive
  std::shared_ptr<ZipArchive> archive;
  std::string images_source;
  if (std::filesystem::is_directory(images_folder, ec)) {
    for (const auto& path : ListImageFiles(images_folder)) image_names.push_back(path.string());
    images_source = images_folder.string();
  } else if (std::filesystem::is_regular_file(images_zip, ec)) {
    archive = std::make_shared<ZipArchive>(images_zip);
    for (const std::string& name : archive->names()) {
      if (IsImageFileName(name)) image_names.push_back(name);
    }
    std::sort(image_names.begin(), image_names.end());
    images_source = images_zip.string();
  } else {
    throw InputError(folder.string(), "is not a DSO folder: it has neither images/ nor images.zip");
  }
  if (image_names.empty()) throw InputError(images_source, "holds no images");

  std::vector<FrameTime> times;
  const std::filesystem::path times_path = folder / "times.txt";
  const bool has_times = std::filesystem::is_regular_file(times_path, ec);
  if (has_times) {
    times = ReadTimes(times_path, image_names, images_source);
  } else {
    const double fps = options.fps > 0 ? options.fps : kDsoDefaultFps;
    for (std::size_t i = 0; i < image_names.size(); ++i) {
      times.push_back({static_cast<double>(i) / fps, std::nullopt});
    }
  }
  std::vector<double> timestamps;
  timestamps.reserve(times.size());
  for (const FrameTime& time : times) timestamps.push_back(time.timestamp);
  if (options.fps > 0) {
    info.fps = options.fps;
  } else {
    info.fps = has_times ? MeasuredFps(timestamps, kDsoDefaultFps) : kDsoDefaultFps;
  }

  const std::filesystem::path response = folder / "pcalib.txt";
  const std::filesystem::path vignette = folder / "vignette.png";
  const bool has_response = std::filesystem::is_regular_file(response, ec);
  const bool has_vignette = std::filesystem::is_regular_file(vignette, ec);
  if (has_response || has_vignette) {
    info.photometric = PhotometricCalibration::Load(
        has_response ? response.string() : "", has_vignette ? vignette.string() : "",
        info.calibration.input.width, info.calibration.input.height);
  }

  std::vector<TimedPose> ground_truth = ReadOverrideOrTumGroundTruth(
      options.ground_truth, folder / "groundtruth.txt", &info.ground_truth_source);
  const std::vector<std::optional<SE3d>> poses =
      AssociatePoses(ground_truth, timestamps, options.gt_tolerance_s, PoseAssociation::kNearest);

  const std::filesystem::path depth_folder = folder / "depth";
  const bool has_depth = std::filesystem::is_directory(depth_folder, ec);
  if (has_depth) {
    const std::filesystem::path scale_file = folder / "depth_scale.txt";
    info.depth_scale = std::filesystem::is_regular_file(scale_file, ec) ? ReadDepthScale(scale_file)
                                                                        : kDsoDefaultDepthScale;
  }

  std::vector<ImageEntry> entries;
  for (std::size_t i = 0; i < image_names.size(); ++i) {
    ImageEntry entry;
    entry.timestamp = times[i].timestamp;
    entry.exposure_ms = times[i].exposure_ms;
    entry.world_from_cam = poses[i];
    entry.image = archive ? images_zip.string() + ":" + image_names[i] : image_names[i];
    if (has_depth) entry.depth = DepthFor(depth_folder, image_names[i]);
    entries.push_back(std::move(entry));
  }

  ImageSequenceDataset::ImageLoader loader;
  if (archive) {
    const std::size_t prefix = images_zip.string().size() + 1;
    loader = [archive, prefix](const ImageEntry& entry, ReadImageInfo* read_info) {
      return mgso::DecodeImageRgb(archive->Read(entry.image.substr(prefix)), entry.image,
                                  read_info);
    };
  }
  return std::make_unique<ImageSequenceDataset>(std::move(info), std::move(entries),
                                                std::move(ground_truth), std::move(loader));
}

}  // namespace mgso::io
