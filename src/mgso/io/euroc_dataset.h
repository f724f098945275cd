#pragma once
// EuRoC MAV sequences (ASL format), monocular from cam0:
//   mav0/cam0/data.csv    "timestamp_ns,filename" per image ('#' header)
//   mav0/cam0/data/       the images
//   mav0/cam0/sensor.yaml resolution, intrinsics, distortion, T_BS, rate_hz
// Ground truth, world_from_cam at the image timestamps, from the first of:
//   1. DatasetOptions::ground_truth (TUM text or EuRoC CSV of cam0 poses);
//   2. mav0/state_groundtruth_estimate0/data.csv (body poses; world_from_cam =
//      world_from_body · T_BS, with that folder's own sensor.yaml T_BS applied when present);
//   3. a cam0-pose CSV at the sequence root whose name matches *GT*cam*.txt (such as
//      V101_GT_left_cam_full.txt); of several, the one whose time range covers the most images,
//      then the one with the fewest poses outside them.
// Poses are interpolated between the two neighbours within gt_tolerance_s (200 Hz ground
// truth), else the nearest one within tolerance.

#include <filesystem>
#include <memory>

#include "mgso/io/dataset.h"
#include "mgso/io/dataset_options.h"

namespace mgso::io {

// `path` is the sequence folder holding mav0/, or mav0 itself. The undistorted output is the
// crop at the input size (as the MGSO paper does for EuRoC) unless options.calibration (or a
// camera.txt at the sequence root) replaces the calibration.
std::unique_ptr<Dataset> OpenEurocDataset(const std::filesystem::path& path,
                                          const DatasetOptions& options);

}  // namespace mgso::io
