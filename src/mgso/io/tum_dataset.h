#pragma once
// TUM RGB-D sequences (https://cvg.cit.tum.de/data/datasets/rgbd-dataset):
//   rgb.txt          "timestamp rgb/<timestamp>.png" per line, '#' comments
//   groundtruth.txt  "timestamp tx ty tz qx qy qz qw" (world_from_cam), optional
//   depth.txt        "timestamp depth/<timestamp>.png", 16-bit, 5000 per metre, optional
// Poses and depth images are associated with each colour image by the nearest timestamp
// within DatasetOptions::gt_tolerance_s (as TUM's associate.py does).

#include <filesystem>
#include <memory>
#include <optional>
#include <string_view>

#include "mgso/camera/camera_file.h"
#include "mgso/io/dataset.h"
#include "mgso/io/dataset_options.h"

namespace mgso::io {

// Depth images store metres × 5000.
inline constexpr double kTumDepthScale = 5000.0;
inline constexpr double kTumFps = 30.0;

// TUM's published calibration of the Kinect of freiburg1, 2 or 3, chosen by a sequence name
// that contains "freiburg1" / "fr1" (etc., case-insensitive): RadTan with k3, cropped to
// 640×480 for fr1 and fr2; the already rectified fr3 as a pinhole passed through. nullopt
// when the name names no camera (or more than one).
std::optional<CameraCalibration> TumCalibrationForName(std::string_view sequence_name);

// Intrinsics from options.calibration, else camera.txt in the folder, else the sequence
// name. Throws InputError naming the file and line for anything malformed (see dataset.h).
std::unique_ptr<Dataset> OpenTumDataset(const std::filesystem::path& folder,
                                        const DatasetOptions& options);

}  // namespace mgso::io
