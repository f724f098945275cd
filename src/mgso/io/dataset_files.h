#pragma once
// What the dataset readers share: the sequence name, the calibration and ground-truth files
// they fall back to or are given, image file listings, and the frame rate estimate.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mgso/camera/camera_file.h"
#include "mgso/io/dataset.h"
#include "mgso/io/dataset_options.h"

namespace mgso::io {

// The absolute path without "..", "." or a trailing separator.
std::filesystem::path NormalizedPath(const std::filesystem::path& path);
// The folder's (or file's) own name, also for "." and paths ending in a separator.
std::string SequenceName(const std::filesystem::path& path);

struct CalibrationFile {
  CameraCalibration calibration;
  std::string source;  // the camera.txt path
};

// options.calibration if set, else `folder`/camera.txt if it exists, else nullopt. Throws
// InputError for a given file that does not exist or is malformed.
std::optional<CalibrationFile> FindCalibrationFile(const std::filesystem::path& folder,
                                                   const DatasetOptions& options);

// The calibration of width × height images from options.intrinsics (a pinhole, or a
// radial-tangential camera cropped to the same size, DSO's default) or options.fov_deg (a
// pinhole centred on the image); nullopt when neither is set. The source says which, as the
// user typed it. Throws InputError when the result is not a valid camera.
std::optional<CalibrationFile> CalibrationFromOptions(const DatasetOptions& options, int width,
                                                      int height);

// A world_from_cam trajectory: EuRoC CSV (timestamp_ns,x,y,z,qw,qx,qy,qz) when its first data
// line has commas, else TUM (t tx ty tz qx qy qz qw). An empty file is an error (a ground
// truth given on purpose should have poses).
std::vector<TimedPose> ReadGroundTruthFile(const std::filesystem::path& path);

// The ground truth of a folder dataset: the --ground-truth override (ReadGroundTruthFile)
// when given, else `tum_file` (TUM format) when it exists, else none. *source names the file
// used (unchanged when none).
std::vector<TimedPose> ReadOverrideOrTumGroundTruth(const std::string& override_path,
                                                    const std::filesystem::path& tum_file,
                                                    std::string* source);

// Extensions (lower case, with the dot) OpenCV's imgcodecs reads.
bool IsImageFileName(const std::filesystem::path& path);
// The image files directly in `folder`, sorted by file name (as DSO sorts them).
std::vector<std::filesystem::path> ListImageFiles(const std::filesystem::path& folder);

// (n − 1) / (t_last − t_first) for increasing timestamps; `fallback` for fewer than 2.
double MeasuredFps(const std::vector<double>& timestamps, double fallback);

// Throws InputError(source, line, ...) unless t > previous (timestamps must increase strictly:
// a repeated or backward timestamp breaks association and real-time pacing).
void RequireIncreasingTimestamp(double previous, double t, const std::string& source, int line);

// Positions of trajectories and ground truth beyond a million kilometres are a corrupt value,
// not a place: their squares overflow the alignment (1e308 read as "collinear poses").
inline constexpr double kMaxPositionMeters = 1e9;
// Throws InputError(source, line, ...) unless every coordinate is within kMaxPositionMeters.
void RequirePlausiblePosition(double x, double y, double z, const std::string& source, int line);

}  // namespace mgso::io
