#include "mgso/io/image_folder_dataset.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "mgso/io/open_dataset.h"
#include "mgso/io/trajectory.h"
#include "mgso/testing/dataset_test_util.h"
#include "mgso/testing/temp_dir.h"

namespace mgso::io {
namespace {

using testing::ExpectInputError;
using testing::PinholeCameraText;

constexpr int kWidth = 24;
constexpr int kHeight = 16;

class ImageFolderTest : public ::testing::Test {
 protected:
  // FOLDER/frame_000.png .. with a non-image file among them.
  std::filesystem::path WriteFolder(int frames) {
    const auto folder = dir_.path() / "phone";
    for (int i = 0; i < frames; ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%03d.png", i);
      testing::WritePatternImage(folder / name, kWidth, kHeight, i);
    }
    dir_.WriteFile("phone/notes.txt", "not an image\n");
    return folder;
  }
  ::mgso::testing::ScopedTempDir dir_;
};

TEST_F(ImageFolderTest, IsDetectedAfterTheOtherLayouts) {
  const auto folder = WriteFolder(2);
  EXPECT_EQ(DetectFormat(folder), "images");
  EXPECT_TRUE(LooksLikeImageFolder(folder));
  EXPECT_FALSE(LooksLikeImageFolder(dir_.path()));  // only a subfolder, no images
}

TEST_F(ImageFolderTest, IntrinsicsGiveAPinholePassedThroughAndFpsTheTimestamps) {
  const auto folder = WriteFolder(3);
  DatasetOptions options;
  options.intrinsics = {20.0, 21.0, 11.5, 7.5};
  options.fps = 12.5;
  const auto dataset = OpenDataset(folder, options);
  const SequenceInfo& info = dataset->info();
  EXPECT_EQ(info.format, "images");
  EXPECT_EQ(info.name, "phone");
  ASSERT_EQ(dataset->size(), 3);
  EXPECT_EQ(ModelName(info.calibration.input), "Pinhole");
  EXPECT_EQ(info.calibration.input.width, kWidth);
  EXPECT_EQ(info.calibration.input.height, kHeight);
  const Eigen::Vector4d k = Intrinsics(info.calibration.input);
  EXPECT_DOUBLE_EQ(k[0], 20.0);
  EXPECT_DOUBLE_EQ(k[1], 21.0);
  EXPECT_DOUBLE_EQ(k[2], 11.5);
  EXPECT_DOUBLE_EQ(k[3], 7.5);
  EXPECT_EQ(info.calibration.output.mode, UndistortSpec::Mode::kNone);
  EXPECT_NE(info.calibration_source.find("--intrinsics 20,21,11.5,7.5"), std::string::npos)
      << info.calibration_source;
  EXPECT_DOUBLE_EQ(info.fps, 12.5);
  EXPECT_DOUBLE_EQ(dataset->ReadFrame(0).timestamp, 0.0);
  const Frame last = dataset->ReadFrame(2);
  EXPECT_DOUBLE_EQ(last.timestamp, 2 / 12.5);
  EXPECT_EQ(last.rgb(0, 0, 0), 20);  // the third image, in file-name order
  EXPECT_NE(last.source.find("frame_002.png"), std::string::npos);
}

TEST_F(ImageFolderTest, EightIntrinsicsAreRadTanCroppedToTheImageSize) {
  const auto folder = WriteFolder(1);
  DatasetOptions options;
  options.intrinsics = {20.0, 20.0, 11.5, 7.5, -0.1, 0.01, 0.001, -0.002};
  const auto dataset = OpenDataset(folder, options);
  const SequenceInfo& info = dataset->info();
  EXPECT_EQ(ModelName(info.calibration.input), "RadTan");
  const std::vector<double> params = Params(info.calibration.input);
  ASSERT_GE(params.size(), 8u);
  EXPECT_DOUBLE_EQ(params[4], -0.1);
  EXPECT_DOUBLE_EQ(params[7], -0.002);
  EXPECT_EQ(info.calibration.output.mode, UndistortSpec::Mode::kCrop);
  EXPECT_EQ(info.calibration.output.width, kWidth);
  EXPECT_DOUBLE_EQ(info.fps, kImageFolderDefaultFps);  // no --fps: 30 Hz with a warning
}

TEST_F(ImageFolderTest, FieldOfViewGivesACentredPinhole) {
  const auto folder = WriteFolder(1);
  DatasetOptions options;
  options.fov_deg = 90.0;
  const auto dataset = OpenDataset(folder, options);
  const Eigen::Vector4d k = Intrinsics(dataset->info().calibration.input);
  // tan(45°) = 1: f is half the width.
  EXPECT_NEAR(k[0], kWidth / 2.0, 1e-12);
  EXPECT_NEAR(k[1], kWidth / 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(k[2], (kWidth - 1) / 2.0);
  EXPECT_DOUBLE_EQ(k[3], (kHeight - 1) / 2.0);
  // 60°: f = 12 / tan(30°).
  options.fov_deg = 60.0;
  const Eigen::Vector4d k60 = Intrinsics(OpenDataset(folder, options)->info().calibration.input);
  EXPECT_NEAR(k60[0], 12.0 / std::tan(std::numbers::pi / 6), 1e-9);
}

TEST_F(ImageFolderTest, ACameraTxtInTheFolderIsUsedWhenNothingIsGiven) {
  const auto folder = WriteFolder(1);
  dir_.WriteFile("phone/camera.txt", PinholeCameraText(kWidth, kHeight, 17.0));
  const auto dataset = OpenDataset(folder);
  EXPECT_NEAR(Intrinsics(dataset->info().calibration.input)[0], 17.0, 1e-9);
  EXPECT_NE(dataset->info().calibration_source.find("camera.txt"), std::string::npos);
}

TEST_F(ImageFolderTest, GroundTruthFromAFileOnTheSameClock) {
  const auto folder = WriteFolder(3);
  std::vector<TimedPose> poses;
  for (int i = 0; i < 3; ++i) poses.push_back({i / 10.0, testing::TestPose(i)});
  WriteTumTrajectory(dir_.path() / "gt.txt", poses);
  DatasetOptions options;
  options.fov_deg = 70;
  options.fps = 10;
  options.ground_truth = (dir_.path() / "gt.txt").string();
  const auto dataset = OpenDataset(folder, options);
  ASSERT_EQ(dataset->ground_truth().size(), 3u);
  const Frame frame = dataset->ReadFrame(2);
  ASSERT_TRUE(frame.world_from_cam.has_value());
  testing::ExpectPoseNear(*frame.world_from_cam, testing::TestPose(2), 1e-6);
}

TEST_F(ImageFolderTest, BadInputNamesTheProblem) {
  const auto folder = WriteFolder(2);
  // No calibration at all: the error says what to pass.
  ExpectInputError([&] { OpenDataset(folder); }, {"phone", "--intrinsics", "--fov", "--calib"});
  DatasetOptions options;
  options.intrinsics = {20.0, 20.0, 11.5};
  ExpectInputError([&] { OpenDataset(folder, options); }, {"intrinsics", "3 numbers"});
  options.intrinsics = {-20.0, 20.0, 11.5, 7.5};
  ExpectInputError([&] { OpenDataset(folder, options); }, {"intrinsics", "positive"});
  options.intrinsics = {20.0, 20.0, 11.5, 7.5};
  options.fov_deg = 60;
  ExpectInputError([&] { OpenDataset(folder, options); }, {"one of"});
  options.intrinsics.clear();
  options.fov_deg = 180;
  ExpectInputError([&] { OpenDataset(folder, options); }, {"fov_deg", "(0, 180)"});
  // A folder of images of two sizes: the odd one is named when read.
  options.fov_deg = 60;
  testing::WritePatternImage(folder / "frame_001.png", kWidth + 2, kHeight, 1);
  const auto dataset = OpenDataset(folder, options);
  ExpectInputError([&] { dataset->ReadFrame(1); }, {"frame_001.png"});
  // An empty folder is not an image folder.
  std::filesystem::create_directories(dir_.path() / "empty");
  options.format = "images";
  ExpectInputError([&] { OpenDataset(dir_.path() / "empty", options); }, {"empty", "no image"});
}

TEST_F(ImageFolderTest, IntrinsicsAreRefusedForDatasetsWithTheirOwnCalibration) {
  dir_.WriteFile("tum/rgb.txt", "0.0 rgb/0.png\n");
  testing::WritePatternImage(dir_.path() / "tum/rgb/0.png", kWidth, kHeight, 0);
  DatasetOptions options;
  options.fov_deg = 60;
  ExpectInputError([&] { OpenDataset(dir_.path() / "tum", options); }, {"tum dataset", "--calib"});
}

}  // namespace
}  // namespace mgso::io
