#pragma once
// One interface for every input: a sequence of frames (timestamp, RGB image, optional
// exposure and ground-truth pose) plus the camera calibration and a nominal frame rate.
//
// Readers return the images as stored (distorted, not photometrically corrected); the
// consumer builds a camera::Undistorter from `calibration` and applies `photometric`.
// Ground truth is world_from_cam in the dataset's world frame, associated to each frame.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mgso/camera/camera_file.h"
#include "mgso/camera/photometric_calibration.h"
#include "mgso/geometry/se3.h"
#include "mgso/image/image.h"

namespace mgso::io {

struct TimedPose {
  double timestamp = 0.0;  // seconds
  SE3d world_from_cam;
};

struct Frame {
  int index = 0;                       // position in the sequence, 0-based
  double timestamp = 0.0;              // seconds, strictly increasing
  ImageRgb8 rgb;                       // gray inputs are replicated to 3 channels
  std::optional<double> exposure_ms;   // when the dataset gives it (DSO times.txt)
  std::optional<SE3d> world_from_cam;  // ground truth associated to this frame
  std::string source;                  // file the image came from (for messages)
};

// What a dataset knows about a frame without decoding its image (for `mgso info`, for
// evaluation, and for planning reads).
struct FrameMetadata {
  int index = 0;
  double timestamp = 0.0;  // seconds
  std::optional<double> exposure_ms;
  std::optional<SE3d> world_from_cam;
  std::string source;      // file the image will be read from
  bool has_depth = false;  // ReadDepth(index) returns an image
};

struct SequenceInfo {
  std::string format;  // "tum", "euroc", "replica", "dso", "video", "camera"
  std::string name;    // sequence name (folder name, file stem)
  std::filesystem::path path;
  CameraCalibration calibration;       // input camera and the undistorted output spec
  std::string calibration_source;      // where it came from: a file, or the defaults used
  PhotometricCalibration photometric;  // identity unless the dataset has pcalib/vignette
  std::string ground_truth_source;     // file the ground truth came from; empty if none
  double fps = 30.0;                   // nominal rate (for real-time pacing)
  bool grayscale = false;              // images were single channel
  std::optional<double> depth_scale;   // e.g. 5000 per metre when depth images exist
};

class Dataset {
 public:
  virtual ~Dataset() = default;

  virtual const SequenceInfo& info() const = 0;
  // Number of frames; std::nullopt for live streams.
  virtual std::optional<int> size() const = 0;
  // Frame i (random access). Streams only support reading in order (InputError otherwise).
  // Throws InputError naming the file for a missing, unreadable or wrong-sized image.
  virtual Frame ReadFrame(int index) = 0;
  // Frame i's timestamp, exposure, ground truth and source without reading its image;
  // std::nullopt for streams, whose timestamps are only known once a frame is decoded.
  virtual std::optional<FrameMetadata> PeekFrame(int /*index*/) const { return std::nullopt; }
  // The dataset's whole ground-truth trajectory (for evaluation; may hold more poses than
  // frames, e.g. EuRoC's 200 Hz); empty when there is none.
  virtual const std::vector<TimedPose>& ground_truth() const = 0;
  // Ground-truth depth of frame i in metres (z along the optical axis, 0 where unknown),
  // when the dataset has depth images; std::nullopt otherwise, and for a frame that no
  // depth image was associated with (TUM RGB-D's depth stream has its own timestamps).
  virtual std::optional<ImageF> ReadDepth(int /*index*/) { return std::nullopt; }
};

}  // namespace mgso::io
