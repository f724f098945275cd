#pragma once
// How a dataset is opened: which reader, which calibration and ground truth, and the
// association tolerance. Settable from YAML and `--set` (mgso/util/options.h).

#include <array>
#include <string>
#include <string_view>

namespace mgso::io {

// The readers OpenDataset knows, in the order DetectFormat tries the folder layouts.
inline constexpr std::array<std::string_view, 6> kDatasetFormats = {"euroc", "tum",   "replica",
                                                                    "dso",   "video", "camera"};

struct DatasetOptions {
  // "auto" (from the folder contents, see DetectFormat) or one of kDatasetFormats.
  std::string format = "auto";
  // A DSO camera.txt replacing the dataset's own intrinsics; required for video and camera.
  std::string calibration;
  // A world_from_cam trajectory replacing the dataset's ground truth: TUM text
  // (t tx ty tz qx qy qz qw, seconds) or, if comma separated, EuRoC CSV
  // (timestamp_ns,x,y,z,qw,qx,qy,qz).
  std::string ground_truth;
  // Largest |t_frame − t_pose| in seconds for a ground-truth pose or a depth image to be
  // associated with a frame (TUM's associate.py uses 0.02).
  double gt_tolerance_s = 0.02;
  // Nominal frame rate in Hz; 0 keeps the dataset's own (30 for TUM, Replica and DSO
  // folders, rate_hz for EuRoC, the container's rate for video). Where a dataset has no
  // timestamps (a DSO folder without times.txt) frame i is at i / fps.
  double fps = 0.0;

  template <class V>
  void VisitFields(V&& v) {
    v("format", format);
    v("calibration", calibration);
    v("ground_truth", ground_truth);
    v("gt_tolerance_s", gt_tolerance_s);
    v("fps", fps);
  }
  // Throws InputError naming the option for an unknown format, a negative or non-finite
  // tolerance or rate.
  void Validate() const;
};

}  // namespace mgso::io
