#include "mgso/io/video_dataset.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "mgso/io/open_dataset.h"
#include "mgso/testing/dataset_test_util.h"
#include "mgso/testing/temp_dir.h"

namespace mgso::io {
namespace {

using testing::ExpectInputError;
using testing::PinholeCameraText;

constexpr int kVideoWidth = 64;
constexpr int kVideoHeight = 48;
constexpr int kFrames = 5;
constexpr double kFps = 10.0;

class VideoDatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    video_ = dir_.path() / "clip.avi";
    cv::VideoWriter writer(video_.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), kFps,
                           cv::Size(kVideoWidth, kVideoHeight));
    if (!writer.isOpened()) GTEST_SKIP() << "OpenCV cannot write MJPG .avi here";
    for (int i = 0; i < kFrames; ++i) {
      // BGR: a blue level that encodes the frame.
      writer.write(cv::Mat(kVideoHeight, kVideoWidth, CV_8UC3, cv::Scalar(40.0 * i, 100, 200)));
    }
    writer.release();
    calibration_ = dir_.WriteFile("camera.txt", PinholeCameraText(kVideoWidth, kVideoHeight));
    options_.calibration = calibration_.string();
  }

  ::mgso::testing::ScopedTempDir dir_;
  std::filesystem::path video_;
  std::filesystem::path calibration_;
  DatasetOptions options_;
};

TEST_F(VideoDatasetTest, ReadsFramesInOrder) {
  const auto dataset = OpenDataset(video_, options_);
  EXPECT_EQ(dataset->info().format, "video");
  EXPECT_EQ(dataset->info().name, "clip");
  EXPECT_NEAR(dataset->info().fps, kFps, 1e-6);
  EXPECT_EQ(dataset->size(), kFrames);
  EXPECT_FALSE(dataset->PeekFrame(0).has_value());
  double previous = -1.0;
  for (int i = 0; i < kFrames; ++i) {
    const Frame frame = dataset->ReadFrame(i);
    EXPECT_EQ(frame.index, i);
    EXPECT_GT(frame.timestamp, previous);
    EXPECT_NEAR(frame.timestamp, i / kFps, 1e-3);
    previous = frame.timestamp;
    // RGB order, within JPEG's error.
    EXPECT_NEAR(frame.rgb(10, 10, 0), 200, 4);
    EXPECT_NEAR(frame.rgb(10, 10, 1), 100, 4);
    EXPECT_NEAR(frame.rgb(10, 10, 2), 40 * i, 4);
  }
  ExpectInputError([&] { dataset->ReadFrame(kFrames); }, {"clip.avi", "frame 5"});
  // Going back to the start reopens the file; skipping is refused.
  EXPECT_NEAR(dataset->ReadFrame(0).rgb(10, 10, 2), 0, 4);
  ExpectInputError([&] { dataset->ReadFrame(3); }, {"clip.avi", "in order"});
}

TEST_F(VideoDatasetTest, NeedsAMatchingCalibration) {
  ExpectInputError([&] { OpenVideoDataset(video_, {}); }, {"clip.avi", "--calib"});
  options_.calibration = dir_.WriteFile("small.txt", PinholeCameraText(32, 24)).string();
  const auto dataset = OpenVideoDataset(video_, options_);
  ExpectInputError([&] { dataset->ReadFrame(0); }, {"clip.avi", "64x48", "32x24"});
}

TEST_F(VideoDatasetTest, UnreadableFiles) {
  const auto garbage = dir_.WriteFile("garbage.mp4", "not a video");
  ExpectInputError([&] { OpenDataset(garbage, options_); }, {"garbage.mp4"});
  ExpectInputError([&] { OpenDataset(dir_.path() / "missing.mp4", options_); }, {"missing.mp4"});
}

TEST_F(VideoDatasetTest, MissingCameraIsAnInputError) {
  DatasetOptions options = options_;
  options.format = "camera";
  ExpectInputError([&] { OpenDataset("/dev/video_mgso_missing", options); },
                   {"/dev/video_mgso_missing"});
  options.calibration.clear();
  ExpectInputError([&] { OpenDataset("0", options); }, {"--calib"});
}

}  // namespace
}  // namespace mgso::io
