#pragma once
// How a dataset is opened: which reader, which calibration and ground truth, and the
// association tolerance. Settable from YAML and `--set` (mgso/util/options.h).

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace mgso::io {

// The readers OpenDataset knows, in the order DetectFormat tries the folder layouts.
inline constexpr std::array<std::string_view, 8> kDatasetFormats = {
    "euroc", "tum", "replica", "dso", "kitti", "images", "video", "camera"};

struct DatasetOptions {
  // "auto" (from the folder contents, see DetectFormat) or one of kDatasetFormats.
  std::string format = "auto";
  // A DSO camera.txt replacing the dataset's own intrinsics. A plain image folder, a video
  // or a camera needs it, or `intrinsics`, or `fov_deg`.
  std::string calibration;
  // Intrinsics given directly (when there is no calibration file): fx, fy, cx, cy in pixels
  // of the images, optionally followed by radial-tangential k1, k2, p1, p2.
  std::vector<double> intrinsics;
  // Or only the horizontal field of view in degrees, when nothing better is known: a
  // pinhole with fx = fy = (w/2) / tan(fov/2) and the principal point at the image centre.
  double fov_deg = 0.0;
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
    v("intrinsics", intrinsics);
    v("fov_deg", fov_deg);
    v("ground_truth", ground_truth);
    v("gt_tolerance_s", gt_tolerance_s);
    v("fps", fps);
  }
  // Throws InputError naming the option for an unknown format, a negative or non-finite
  // tolerance or rate, intrinsics of the wrong count or sign, a field of view outside
  // (0, 180), or more than one of calibration, intrinsics and fov_deg.
  void Validate() const;
};

}  // namespace mgso::io
