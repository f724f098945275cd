#include "mgso/io/video_dataset.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "mgso/image/opencv_bridge.h"
#include "mgso/io/dataset_files.h"
#include "mgso/io/pose_association.h"
#include "mgso/util/error.h"

namespace mgso::io {
namespace {

constexpr double kDefaultFps = 30.0;
// Some backends report nonsense rates (e.g. 90000, the MPEG clock) for streams without one.
constexpr double kMaxPlausibleFps = 1000.0;

bool IsDeviceIndex(const std::string& device) {
  return !device.empty() && device.size() < 4 &&
         std::all_of(device.begin(), device.end(),
                     [](unsigned char c) { return std::isdigit(c) != 0; });
}

CalibrationFile RequireCalibration(const std::string& source, const DatasetOptions& options,
                                   const std::string& kind) {
  if (!options.intrinsics.empty() || options.fov_deg > 0) {
    // The intrinsics are in pixels of the stream's frames: ask the backend for their size.
    cv::VideoCapture probe;
    if (IsDeviceIndex(source)) {
      probe.open(std::stoi(source));
    } else {
      probe.open(source);
    }
    const int width = static_cast<int>(probe.get(cv::CAP_PROP_FRAME_WIDTH));
    const int height = static_cast<int>(probe.get(cv::CAP_PROP_FRAME_HEIGHT));
    if (!probe.isOpened() || width <= 0 || height <= 0) {
      throw InputError(source, "cannot be opened to read its frame size (for --intrinsics/--fov)");
    }
    return *CalibrationFromOptions(options, width, height);
  }
  if (options.calibration.empty()) {
    throw InputError(source, kind +
                                 " has no calibration of its own; pass a DSO camera.txt "
                                 "with --calib FILE, or --intrinsics fx,fy,cx,cy[,k1,k2,p1,p2], "
                                 "or --fov DEGREES");
  }
  std::optional<CalibrationFile> file = FindCalibrationFile({}, options);
  MGSO_CHECK(file.has_value(), "a given calibration is always read");
  return *file;
}

// A video file or camera read in order through cv::VideoCapture.
class VideoDataset : public Dataset {
 public:
  // fps: the nominal rate, or 0 for the one the backend reports.
  VideoDataset(SequenceInfo info, std::string source, bool live, double fps,
               std::vector<TimedPose> ground_truth, double gt_tolerance_s)
      : info_(std::move(info)),
        source_(std::move(source)),
        live_(live),
        forced_rate_(fps > 0),
        ground_truth_(std::move(ground_truth)),
        gt_tolerance_s_(gt_tolerance_s) {
    Open();
    const double reported = capture_.get(cv::CAP_PROP_FPS);
    info_.fps =
        fps > 0 ? fps : (reported > 0 && reported < kMaxPlausibleFps ? reported : kDefaultFps);
    if (!live_) {
      const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
      if (count >= 1 && count < 1e9) size_ = static_cast<int>(count);
    }
  }

  const SequenceInfo& info() const override { return info_; }
  std::optional<int> size() const override { return size_; }
  const std::vector<TimedPose>& ground_truth() const override { return ground_truth_; }

  Frame ReadFrame(int index) override {
    MGSO_CHECK(index >= 0, "negative frame index " << index);
    if (index == 0 && next_index_ > 0) {
      if (live_) throw InputError(source_, "a live camera cannot go back to its first frame");
      Open();
    }
    if (index != next_index_) {
      throw InputError(source_, "frames of a " + std::string(live_ ? "camera" : "video") +
                                    " can only be read in order (asked for frame " +
                                    std::to_string(index) + ", the next one is " +
                                    std::to_string(next_index_) + ")");
    }
    cv::Mat bgr;
    bool ok = false;
    try {
      ok = capture_.read(bgr);
    } catch (const cv::Exception& e) {
      throw InputError(source_,
                       "frame " + std::to_string(index) + " cannot be decoded: " + e.what());
    }
    if (!ok || bgr.empty()) {
      if (live_) throw InputError(source_, "the camera stopped delivering frames");
      throw InputError(source_, "frame " + std::to_string(index) + " cannot be read" +
                                    (size_ ? " (the video reports " + std::to_string(*size_) +
                                                 " frames; is it truncated?)"
                                           : " (end of the video)"));
    }
    Frame frame;
    frame.index = index;
    frame.timestamp = NextTimestamp();
    frame.rgb = ToRgb(bgr, index);
    frame.source = source_ + " frame " + std::to_string(index);
    if (!ground_truth_.empty()) {
      frame.world_from_cam =
          AssociatePose(ground_truth_, frame.timestamp, gt_tolerance_s_, PoseAssociation::kNearest);
    }
    last_timestamp_ = frame.timestamp;
    ++next_index_;
    return frame;
  }

 private:
  void Open() {
    capture_.release();
    bool opened = false;
    try {
      if (IsDeviceIndex(source_)) {
        opened = capture_.open(std::stoi(source_));
      } else {
        // The backend that reads the file (or device) is tried first, so that a failure does
        // not go through every backend (and their warnings) before the generic attempt.
        opened = capture_.open(source_, live_ ? cv::CAP_V4L2 : cv::CAP_FFMPEG) ||
                 capture_.open(source_, cv::CAP_ANY);
      }
    } catch (const cv::Exception& e) {
      throw InputError(source_, std::string("cannot be opened: ") + e.what());
    }
    if (!opened || !capture_.isOpened()) {
      throw InputError(source_, live_ ? "camera cannot be opened"
                                      : "cannot be opened as a video (unknown format or codec?)");
    }
    if (live_) {
      capture_.set(cv::CAP_PROP_FRAME_WIDTH, info_.calibration.input.width);
      capture_.set(cv::CAP_PROP_FRAME_HEIGHT, info_.calibration.input.height);
      start_ = std::chrono::steady_clock::now();
    }
    next_index_ = 0;
    last_timestamp_.reset();
  }

  double NextTimestamp() {
    const double period = 1.0 / info_.fps;
    double t = 0.0;
    if (live_) {
      t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    } else if (forced_rate_) {
      t = next_index_ * period;  // --fps: the user's rate instead of the container's times
    } else {
      t = capture_.get(cv::CAP_PROP_POS_MSEC) * 1e-3;
      if (!std::isfinite(t) || t < 0) t = next_index_ * period;
    }
    // Backends that report no presentation time (or repeat one) fall back to the rate.
    if (last_timestamp_ && !(t > *last_timestamp_)) t = *last_timestamp_ + period;
    return t;
  }

  ImageRgb8 ToRgb(const cv::Mat& frame, int index) const {
    const Camera& camera = info_.calibration.input;
    if (frame.cols != camera.width || frame.rows != camera.height) {
      throw InputError(source_, "frame " + std::to_string(index) + " is " +
                                    std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
                                    " but the calibration (" + info_.calibration_source +
                                    ") is for " + std::to_string(camera.width) + "x" +
                                    std::to_string(camera.height));
    }
    return CvMatToRgb8(frame, source_);
  }

  SequenceInfo info_;
  std::string source_;
  bool live_ = false;
  bool forced_rate_ = false;  // a file's frames at i / fps (DatasetOptions::fps)
  std::vector<TimedPose> ground_truth_;
  double gt_tolerance_s_ = 0.0;
  cv::VideoCapture capture_;
  std::optional<int> size_;
  int next_index_ = 0;
  std::optional<double> last_timestamp_;
  std::chrono::steady_clock::time_point start_;
};

SequenceInfo StreamInfo(const std::string& format, const std::string& name,
                        const std::filesystem::path& path, const CalibrationFile& calibration) {
  SequenceInfo info;
  info.format = format;
  info.name = name;
  info.path = path;
  info.calibration = calibration.calibration;
  info.calibration_source = calibration.source;
  return info;
}

std::vector<TimedPose> StreamGroundTruth(const DatasetOptions& options, SequenceInfo& info) {
  if (options.ground_truth.empty()) return {};
  info.ground_truth_source = options.ground_truth;
  return ReadGroundTruthFile(options.ground_truth);
}

}  // namespace

std::unique_ptr<Dataset> OpenVideoDataset(const std::filesystem::path& path,
                                          const DatasetOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path.string(), "does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path.string(), "is not a video file");
  }
  const CalibrationFile calibration = RequireCalibration(path.string(), options, "a video");
  SequenceInfo info = StreamInfo("video", path.stem().string(), path, calibration);
  std::vector<TimedPose> ground_truth = StreamGroundTruth(options, info);
  return std::make_unique<VideoDataset>(info, path.string(), /*live=*/false, options.fps,
                                        std::move(ground_truth), options.gt_tolerance_s);
}

std::unique_ptr<Dataset> OpenCameraDataset(const std::string& device,
                                           const DatasetOptions& options) {
  std::error_code ec;
  if (!IsDeviceIndex(device) && !std::filesystem::exists(device, ec)) {
    throw InputError(device, "camera device does not exist");
  }
  const CalibrationFile calibration = RequireCalibration(device, options, "a live camera");
  const std::string name =
      IsDeviceIndex(device) ? "camera" + device : std::filesystem::path(device).filename().string();
  SequenceInfo info = StreamInfo("camera", name, device, calibration);
  std::vector<TimedPose> ground_truth = StreamGroundTruth(options, info);
  return std::make_unique<VideoDataset>(info, device, /*live=*/true, options.fps,
                                        std::move(ground_truth), options.gt_tolerance_s);
}

}  // namespace mgso::io
