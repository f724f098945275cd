#include "mgso/io/tum_dataset.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <gtest/gtest.h>

#include "mgso/io/config.h"
#include "mgso/io/open_dataset.h"
#include "mgso/testing/dataset_test_util.h"
#include "mgso/testing/temp_dir.h"

namespace mgso::io {
namespace {

using testing::ExpectInputError;
using testing::ExpectPoseNear;
using testing::PinholeCameraText;
using testing::TestPose;
using testing::WritePatternImage;

constexpr int kWidth = 32;
constexpr int kHeight = 24;

std::string Format(double t) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6f", t);
  return text;
}

class TumDatasetTest : public ::testing::Test {
 protected:
  // seq/ with camera.txt, rgb.txt (comments first, as TUM writes it) and the listed images.
  std::filesystem::path WriteSequence(const std::vector<double>& times,
                                      const std::string& name = "seq") {
    auto folder = dir_.path() / name;
    dir_.WriteFile(name + "/camera.txt", PinholeCameraText(kWidth, kHeight));
    std::string list = "# color images\n# file: 'test.bag'\n# timestamp filename\n";
    for (std::size_t i = 0; i < times.size(); ++i) {
      const std::string relative = "rgb/" + Format(times[i]) + ".png";
      list += Format(times[i]) + " " + relative + "\n";
      WritePatternImage(folder / relative, kWidth, kHeight, static_cast<int>(i));
    }
    dir_.WriteFile(name + "/rgb.txt", list);
    return folder;
  }

  ::mgso::testing::ScopedTempDir dir_;
};

TEST_F(TumDatasetTest, ReadsFramesWithNearestGroundTruthAndDepth) {
  const std::vector<double> image_times = {1.0, 1.033, 1.066, 1.5};
  const auto folder = WriteSequence(image_times);
  // Ground truth every 10 ms from 0.996 to 1.076, written in TUM's qx qy qz qw order.
  std::vector<double> gt_times;
  std::ostringstream gt;
  gt << "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
  gt.precision(17);
  for (int k = 0; k <= 8; ++k) {
    const double t = 0.996 + 0.01 * k;
    gt_times.push_back(t);
    const SE3d pose = TestPose(k);
    const Quatd& q = pose.unit_quaternion();
    gt << t << " " << pose.translation().x() << " " << pose.translation().y() << " "
       << pose.translation().z() << " " << q.x() << " " << q.y() << " " << q.z() << " " << q.w()
       << "\n";
  }
  dir_.WriteFile("seq/groundtruth.txt", gt.str());
  // Depth at 1.001 and 1.070: frames 0 and 2 are within 20 ms of one, frames 1 and 3 are not.
  ImageU16 depth(kWidth, kHeight, 5000);
  depth(3, 4) = 12345;
  std::filesystem::create_directories(folder / "depth");
  WriteImage(folder / "depth/1.001000.png", depth);
  WriteImage(folder / "depth/1.070000.png", ImageU16(kWidth, kHeight, 2500));
  dir_.WriteFile("seq/depth.txt",
                 "# depth maps\n1.001000 depth/1.001000.png\n1.070000 depth/1.070000.png\n");

  const auto dataset = OpenDataset(folder);
  EXPECT_EQ(dataset->info().format, "tum");
  EXPECT_EQ(dataset->info().name, "seq");
  EXPECT_EQ(dataset->info().fps, 30.0);
  ASSERT_EQ(dataset->size(), 4);
  EXPECT_EQ(dataset->ground_truth().size(), 9u);
  EXPECT_EQ(dataset->info().calibration_source, (folder / "camera.txt").string());

  for (int i = 0; i < 4; ++i) {
    const Frame frame = dataset->ReadFrame(i);
    EXPECT_EQ(frame.index, i);
    EXPECT_DOUBLE_EQ(frame.timestamp, image_times[static_cast<std::size_t>(i)]);
    EXPECT_EQ(frame.rgb(5, 7, 0), 10 * i);  // the frame's own image
    EXPECT_EQ(frame.rgb(5, 7, 1), 5);
    // The nearest ground-truth sample by brute force, if within 20 ms.
    int best = -1;
    for (int k = 0; k <= 8; ++k) {
      const double d = std::abs(gt_times[static_cast<std::size_t>(k)] - frame.timestamp);
      if (d <= 0.02 &&
          (best < 0 || d < std::abs(gt_times[static_cast<std::size_t>(best)] - frame.timestamp))) {
        best = k;
      }
    }
    ASSERT_EQ(frame.world_from_cam.has_value(), best >= 0) << "frame " << i;
    if (best >= 0) ExpectPoseNear(*frame.world_from_cam, TestPose(best), 1e-12);
  }

  EXPECT_EQ(dataset->info().depth_scale, 5000.0);
  const auto depth0 = dataset->ReadDepth(0);
  ASSERT_TRUE(depth0.has_value());
  EXPECT_FLOAT_EQ((*depth0)(0, 0), 1.0f);
  EXPECT_FLOAT_EQ((*depth0)(3, 4), 12345.0f / 5000.0f);
  EXPECT_FALSE(dataset->ReadDepth(1).has_value());
  EXPECT_FLOAT_EQ((*dataset->ReadDepth(2))(0, 0), 0.5f);
  EXPECT_TRUE(dataset->PeekFrame(2)->has_depth);
  EXPECT_FALSE(dataset->PeekFrame(3)->has_depth);
}

TEST_F(TumDatasetTest, PublishedCalibrationsByName) {
  const auto fr1 = TumCalibrationForName("rgbd_dataset_freiburg1_xyz");
  ASSERT_TRUE(fr1.has_value());
  EXPECT_EQ(ModelName(fr1->input), "RadTan");
  const std::vector<double> expected1 = {517.3,   516.5,   318.6,  255.3, 0.2624,
                                         -0.9531, -0.0054, 0.0026, 1.1633};
  EXPECT_EQ(Params(fr1->input), expected1);
  EXPECT_EQ(fr1->input.width, 640);
  EXPECT_EQ(fr1->input.height, 480);
  EXPECT_EQ(fr1->output, UndistortSpec::Crop(640, 480));

  const auto fr2 = TumCalibrationForName("FR2_desk");
  ASSERT_TRUE(fr2.has_value());
  const std::vector<double> expected2 = {520.9,   521.0,   325.1,   249.7, 0.2312,
                                         -0.7849, -0.0033, -0.0001, 0.9172};
  EXPECT_EQ(Params(fr2->input), expected2);

  const auto fr3 = TumCalibrationForName("rgbd_dataset_freiburg3_long_office_household");
  ASSERT_TRUE(fr3.has_value());
  EXPECT_TRUE(IsPinhole(fr3->input));
  EXPECT_EQ(Params(fr3->input), (std::vector<double>{535.4, 539.2, 320.1, 247.6}));
  EXPECT_EQ(fr3->output, UndistortSpec::None(640, 480));

  EXPECT_FALSE(TumCalibrationForName("my_sequence").has_value());
  EXPECT_FALSE(TumCalibrationForName("fr10").has_value());
  EXPECT_FALSE(TumCalibrationForName("fr1_vs_fr2").has_value());
}

TEST_F(TumDatasetTest, UsesThePublishedCalibrationOfTheFolderName) {
  const auto folder = dir_.path() / "rgbd_dataset_freiburg3_test";
  WritePatternImage(folder / "rgb/1.png", 640, 480, 0);
  dir_.WriteFile("rgbd_dataset_freiburg3_test/rgb.txt", "1.0 rgb/1.png\n");
  const auto dataset = OpenTumDataset(folder, {});
  EXPECT_TRUE(IsPinhole(dataset->info().calibration.input));
  EXPECT_EQ(dataset->info().calibration.output, UndistortSpec::None(640, 480));
  EXPECT_EQ(dataset->ReadFrame(0).rgb.width(), 640);
  EXPECT_FALSE(dataset->ReadDepth(0).has_value());
  EXPECT_TRUE(dataset->ground_truth().empty());
}

TEST_F(TumDatasetTest, CalibrationOptionOverridesTheFolder) {
  const auto folder = WriteSequence({1.0});
  const auto other = dir_.WriteFile("other.txt", PinholeCameraText(kWidth, kHeight, 77.0));
  DatasetOptions options;
  options.calibration = other.string();
  const auto dataset = OpenTumDataset(folder, options);
  EXPECT_EQ(Intrinsics(dataset->info().calibration.input)[0], 77.0);
  EXPECT_EQ(dataset->info().calibration_source, other.string());
}

TEST_F(TumDatasetTest, UnknownCameraAsksForACalibration) {
  const auto folder = dir_.path() / "my_recording";
  WritePatternImage(folder / "rgb/1.png", 640, 480, 0);
  dir_.WriteFile("my_recording/rgb.txt", "1.0 rgb/1.png\n");
  ExpectInputError([&] { OpenTumDataset(folder, {}); }, {"my_recording", "--calib"});
  DatasetOptions options;
  options.calibration = (dir_.path() / "missing.txt").string();
  ExpectInputError([&] { OpenTumDataset(folder, options); }, {"missing.txt"});
}

TEST_F(TumDatasetTest, BadListingsNameFileAndLine) {
  const auto folder = WriteSequence({1.0, 2.0});
  const std::string rgb = (folder / "rgb.txt").string();
  const std::string header = "# a\n# b\n";
  dir_.WriteFile("seq/rgb.txt", header + "1.0 rgb/1.000000.png\n2.0 rgb/missing.png\n");
  ExpectInputError([&] { OpenTumDataset(folder, {}); }, {rgb + ":4", "missing.png"});
  dir_.WriteFile("seq/rgb.txt", header + "1.0 rgb/1.000000.png extra\n");
  ExpectInputError([&] { OpenTumDataset(folder, {}); }, {rgb + ":3", "timestamp path"});
  dir_.WriteFile("seq/rgb.txt", header + "one rgb/1.000000.png\n");
  ExpectInputError([&] { OpenTumDataset(folder, {}); }, {rgb + ":3", "'one'"});
  dir_.WriteFile("seq/rgb.txt", header + "2.0 rgb/2.000000.png\n1.0 rgb/1.000000.png\n");
  ExpectInputError([&] { OpenTumDataset(folder, {}); }, {rgb + ":4", "back in time"});
  dir_.WriteFile("seq/rgb.txt", header + "1.0 rgb/1.000000.png\n1.0 rgb/2.000000.png\n");
  ExpectInputError([&] { OpenTumDataset(folder, {}); }, {rgb + ":4", "repeats"});
  dir_.WriteFile("seq/rgb.txt", header);
  ExpectInputError([&] { OpenTumDataset(folder, {}); }, {rgb, "no images"});
  std::filesystem::remove(folder / "rgb.txt");
  ExpectInputError([&] { OpenTumDataset(folder, {}); }, {rgb});
}

TEST_F(TumDatasetTest, MalformedGroundTruthNamesFileAndLine) {
  const auto folder = WriteSequence({1.0});
  dir_.WriteFile("seq/groundtruth.txt", "# gt\n1.0 0 0 0 0 0 0 1\n1.1 0 0 0 0 0 1\n");
  ExpectInputError([&] { OpenTumDataset(folder, {}); },
                   {(folder / "groundtruth.txt").string() + ":3"});
  dir_.WriteFile("seq/groundtruth.txt", "1.0 0 0 0 0 0 0 0\n");
  ExpectInputError([&] { OpenTumDataset(folder, {}); },
                   {(folder / "groundtruth.txt").string() + ":1", "quaternion"});
}

TEST_F(TumDatasetTest, BadImagesFailAtReadFrameNamingTheImage) {
  const auto folder = WriteSequence({1.0, 2.0, 3.0});
  // Frame 1 truncated to half its bytes, frame 2 of the wrong size.
  const auto truncated = folder / "rgb/2.000000.png";
  const std::string bytes = ReadTextFile(truncated);
  dir_.WriteFile("seq/rgb/2.000000.png", bytes.substr(0, bytes.size() / 2));
  WritePatternImage(folder / "rgb/3.000000.png", kWidth / 2, kHeight, 2);
  const auto dataset = OpenTumDataset(folder, {});
  EXPECT_NO_THROW(dataset->ReadFrame(0));
  ExpectInputError([&] { dataset->ReadFrame(1); }, {"2.000000.png"});
  ExpectInputError([&] { dataset->ReadFrame(2); }, {"3.000000.png", "16x24", "32x24"});
}

}  // namespace
}  // namespace mgso::io
