#include "mgso/io/open_dataset.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <optional>
#include <string_view>

#include "mgso/io/dso_dataset.h"
#include "mgso/io/euroc_dataset.h"
#include "mgso/io/image_folder_dataset.h"
#include "mgso/io/kitti_dataset.h"
#include "mgso/io/replica_dataset.h"
#include "mgso/io/tum_dataset.h"
#include "mgso/io/video_dataset.h"
#include "mgso/util/error.h"
#include "mgso/util/options.h"

namespace mgso::io {
namespace {

constexpr std::array<std::string_view, 14> kVideoExtensions = {
    ".mp4",  ".m4v", ".mov", ".avi", ".mkv", ".webm", ".mpg",
    ".mpeg", ".wmv", ".flv", ".ts",  ".mts", ".3gp",  ".mjpeg"};

bool HasVideoExtension(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return std::find(kVideoExtensions.begin(), kVideoExtensions.end(), extension) !=
         kVideoExtensions.end();
}

std::string FormatList() {
  std::string list;
  for (std::string_view format : kDatasetFormats) {
    list += (list.empty() ? "" : ", ") + std::string(format);
  }
  return list;
}

// "does not exist" only when it does not: a name over 255 bytes or a symlink loop says so.
void RequireExists(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return;
  if (!ec || ec == std::errc::no_such_file_or_directory) {
    throw InputError(path.string(), "does not exist");
  }
  throw InputError(path.string(), "cannot be opened: " + ec.message());
}

}  // namespace

void DatasetOptions::Validate() const {
  const bool known = format == "auto" || std::find(kDatasetFormats.begin(), kDatasetFormats.end(),
                                                   format) != kDatasetFormats.end();
  Require(known, "dataset.format",
          "'" + format + "' is not a dataset format; expected auto, " + FormatList());
  Require(std::isfinite(gt_tolerance_s) && gt_tolerance_s >= 0, "dataset.gt_tolerance_s",
          "must be a non-negative number of seconds");
  // A rate near 0 would make a real-time run wait for ever between frames.
  Require(std::isfinite(fps) && (fps == 0 || (fps >= 0.01 && fps <= 10000)), "dataset.fps",
          "must be a rate in Hz in [0.01, 10000], or 0 for the dataset's own");
  Require(intrinsics.empty() || intrinsics.size() == 4 || intrinsics.size() == 8,
          "dataset.intrinsics",
          "takes fx,fy,cx,cy or fx,fy,cx,cy,k1,k2,p1,p2 (" + std::to_string(intrinsics.size()) +
              " numbers given)");
  for (double v : intrinsics)
    Require(std::isfinite(v), "dataset.intrinsics", "must be finite numbers");
  if (!intrinsics.empty()) {
    Require(intrinsics[0] > 0 && intrinsics[1] > 0 && intrinsics[0] < 1e6 && intrinsics[1] < 1e6,
            "dataset.intrinsics", "fx and fy must be positive focal lengths in pixels (below 1e6)");
  }
  Require(std::isfinite(fov_deg) && fov_deg >= 0 && fov_deg < 180, "dataset.fov_deg",
          "must be a horizontal field of view in degrees in (0, 180), or 0 for none");
  const int given = !calibration.empty() + !intrinsics.empty() + (fov_deg > 0);
  Require(given <= 1, "dataset.calibration",
          "give one of a calibration file (--calib), --intrinsics and --fov, not several");
}

std::string DetectFormat(const std::filesystem::path& path) {
  std::error_code ec;
  const std::string source = path.string();
  if (path.string().rfind("/dev/video", 0) == 0) return "camera";
  RequireExists(path);
  if (std::filesystem::is_regular_file(path, ec)) {
    if (HasVideoExtension(path)) return "video";
    throw InputError(source,
                     "is a file without a video extension (.mp4, .avi, .mkv, ...); give a dataset "
                     "folder, a video, or --format video to read it as one anyway");
  }
  if (!std::filesystem::is_directory(path, ec)) {
    throw InputError(source, "is neither a folder nor a video file");
  }
  const auto is_dir = [&](const char* name) {
    return std::filesystem::is_directory(path / name, ec);
  };
  const auto is_file = [&](const char* name) {
    return std::filesystem::is_regular_file(path / name, ec);
  };
  if (is_dir("mav0") || (path.filename() == "mav0" && is_dir("cam0")) || is_file("cam0/data.csv")) {
    return "euroc";
  }
  if (is_file("rgb.txt")) return "tum";
  if (is_dir("results") && is_file("traj.txt")) return "replica";
  if (is_dir("images") || is_file("images.zip")) return "dso";
  if (LooksLikeKittiFolder(path)) return "kitti";
  if (LooksLikeImageFolder(path)) return "images";
  throw InputError(source,
                   "unknown dataset layout: looked for mav0/ (EuRoC), rgb.txt (TUM RGB-D), "
                   "results/ with traj.txt (Replica), images/ or images.zip with camera.txt "
                   "(DSO), calib.txt with image_0/..image_3/ (KITTI), image files (a folder of "
                   "images); choose a reader with --format (" +
                       FormatList() + ")");
}

std::unique_ptr<Dataset> OpenDataset(const std::filesystem::path& path,
                                     const DatasetOptions& options) {
  options.Validate();
  const std::string format = options.format == "auto" ? DetectFormat(path) : options.format;
  if ((!options.intrinsics.empty() || options.fov_deg > 0) && format != "images" &&
      format != "video" && format != "camera") {
    throw InputError(path.string(),
                     "is a " + format +
                         " dataset, which has its own calibration; --intrinsics and --fov are "
                         "for image folders, videos and cameras (replace a dataset's "
                         "calibration with --calib camera.txt)");
  }
  if (format == "camera") return OpenCameraDataset(path.string(), options);
  std::error_code ec;
  RequireExists(path);
  if (format == "video") return OpenVideoDataset(path, options);
  if (!std::filesystem::is_directory(path, ec)) {
    throw InputError(path.string(), "is not a folder (a " + format + " dataset is one)");
  }
  if (format == "euroc") return OpenEurocDataset(path, options);
  if (format == "tum") return OpenTumDataset(path, options);
  if (format == "replica") return OpenReplicaDataset(path, options);
  if (format == "dso") return OpenDsoDataset(path, options);
  if (format == "kitti") return OpenKittiDataset(path, options);
  if (format == "images") return OpenImageFolderDataset(path, options);
  MGSO_CHECK(false, "format '" << format << "' passed validation but has no reader");
  return nullptr;
}

void RequireFirstFrameInside(const Dataset& dataset, int first_frame, const std::string& option) {
  const std::optional<int> size = dataset.size();
  if (!size || first_frame < *size) return;
  const std::string frames =
      *size == 0 ? "no frames"
                 : std::to_string(*size) + " frames (0 to " + std::to_string(*size - 1) + ")";
  Require(false, option,
          std::to_string(first_frame) + " is past the end of " + dataset.info().path.string() +
              ", which has " + frames);
}

}  // namespace mgso::io
