#include "mgso/io/kitti_dataset.h"

#include <cstdio>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/camera/camera_models.h"
#include "mgso/io/trajectory.h"
#include "mgso/testing/dataset_test_util.h"
#include "mgso/testing/temp_dir.h"

namespace mgso::io {
namespace {

using testing::ExpectInputError;
using testing::ExpectPoseNear;
using testing::PinholeCameraText;
using testing::TestPose;

constexpr int kWidth = 32;
constexpr int kHeight = 24;

// Camera 0 at the origin of the rig; camera 1 a stereo partner 0.54 m to the right (KITTI's
// baseline); camera 2 with other intrinsics and tk = K^-1 P2(:,3) = (0.05, 0.01, 0.02):
// (5.82 - 16 * 0.02) / 110 = 0.05 and (1.29 - 12 * 0.02) / 105 = 0.01.
constexpr const char* kP0 = "100 0 15.5 0 0 100 11.5 0 0 0 1 0";
constexpr const char* kP1 = "100 0 15.5 -54 0 100 11.5 0 0 0 1 0";
constexpr const char* kP2 = "110 0 16 5.82 0 105 12 1.29 0 0 1 0.02";
constexpr const char* kP3 = "110 0 16 -53.58 0 105 12 1.29 0 0 1 0.02";
const Vec3d kCam2FromCam0(0.05, 0.01, 0.02);

std::string LabelledCalib() {
  return std::string("P0: ") + kP0 + "\nP1: " + kP1 + "\nP2: " + kP2 + "\nP3: " + kP3 +
         "\nTr: 1 0 0 0 0 1 0 0 0 0 1 0\n";
}

std::string BareCalib() {
  // A fifth bare line (Tr in the labelled order) is not needed and ignored.
  return std::string(kP0) + "\n" + kP1 + "\n" + kP2 + "\n" + kP3 + "\n1 0 0 0 0 1 0 0 0 0 1 0\n";
}

std::string ImageName(int i) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", i);
  return name;
}

ImageU8 GrayImage(int frame) { return testing::GrayPatternImage(kWidth, kHeight, frame); }

std::string PoseLine(const SE3d& pose) { return testing::PoseMatrixLine(pose, 3); }

class KittiDatasetTest : public ::testing::Test {
 protected:
  // sequences/00 with `frames` images in each of image_<camera>/ (gray for 0 and 1, colour
  // for 2 and 3, as KITTI has them) and calib.txt when `calib` is not empty.
  std::filesystem::path WriteSequence(std::initializer_list<int> cameras, int frames,
                                      const std::string& calib = LabelledCalib()) {
    const auto folder = dir_.path() / "sequences" / "00";
    for (int camera : cameras) {
      const auto images = folder / ("image_" + std::to_string(camera));
      std::filesystem::create_directories(images);
      for (int i = 0; i < frames; ++i) {
        if (camera < 2) {
          WriteImage(images / ImageName(i), GrayImage(i));
        } else {
          testing::WritePatternImage(images / ImageName(i), kWidth, kHeight, i);
        }
      }
    }
    if (!calib.empty()) Write("calib.txt", calib);
    return folder;
  }

  std::filesystem::path Write(const std::string& name, const std::string& contents) {
    return dir_.WriteFile("sequences/00/" + name, contents);
  }

  std::string PathOf(const std::string& name) const {
    return (dir_.path() / "sequences" / "00" / name).string();
  }

  ::mgso::testing::ScopedTempDir dir_;
};

TEST_F(KittiDatasetTest, ReadsLabelledCalibTimesAndPoses) {
  const auto folder = WriteSequence({0}, 3);
  Write("times.txt", "5.000000e+00\n5.125000e+00\n5.250000e+00\n");
  Write("poses.txt", PoseLine(TestPose(0)) + PoseLine(TestPose(1)) + PoseLine(TestPose(2)));

  const auto dataset = OpenKittiDataset(folder, {});
  const SequenceInfo& info = dataset->info();
  EXPECT_EQ(info.format, "kitti");
  EXPECT_EQ(info.name, "00");
  EXPECT_TRUE(info.grayscale);
  EXPECT_NEAR(info.fps, 8.0, 1e-9);  // measured from times.txt
  EXPECT_NE(info.calibration_source.find("calib.txt, P0"), std::string::npos);
  EXPECT_EQ(info.ground_truth_source, PathOf("poses.txt"));
  const Camera& camera = info.calibration.input;
  EXPECT_TRUE(IsPinhole(camera));
  EXPECT_EQ(camera.width, kWidth);
  EXPECT_EQ(camera.height, kHeight);
  EXPECT_EQ(Intrinsics(camera), Eigen::Vector4d(100, 100, 15.5, 11.5));
  EXPECT_EQ(info.calibration.output, UndistortSpec::None(kWidth, kHeight));

  ASSERT_EQ(dataset->size(), 3);
  ASSERT_EQ(dataset->ground_truth().size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const Frame frame = dataset->ReadFrame(i);
    EXPECT_DOUBLE_EQ(frame.timestamp, 5.0 + 0.125 * i);
    EXPECT_EQ(frame.rgb(4, 2, 0), 20 * i + 4);
    EXPECT_EQ(frame.rgb(4, 2, 2), 20 * i + 4);
    EXPECT_NE(frame.source.find("image_0"), std::string::npos);
    ASSERT_TRUE(frame.world_from_cam.has_value());
    // P0 has no offset: the poses are camera 0's as written.
    ExpectPoseNear(*frame.world_from_cam, TestPose(i), 1e-12);
    EXPECT_DOUBLE_EQ(dataset->ground_truth()[static_cast<std::size_t>(i)].timestamp,
                     5.0 + 0.125 * i);
    ExpectPoseNear(dataset->ground_truth()[static_cast<std::size_t>(i)].world_from_cam, TestPose(i),
                   1e-12);
  }
}

TEST_F(KittiDatasetTest, ReadsBareCalibLines) {
  const auto folder = WriteSequence({2}, 2, BareCalib());
  const auto dataset = OpenKittiDataset(folder, {});
  EXPECT_FALSE(dataset->info().grayscale);
  EXPECT_EQ(Intrinsics(dataset->info().calibration.input), Eigen::Vector4d(110, 105, 16, 12));
  EXPECT_NE(dataset->info().calibration_source.find("P2"), std::string::npos);
  EXPECT_TRUE(dataset->ground_truth().empty());
  EXPECT_FALSE(dataset->PeekFrame(0)->world_from_cam.has_value());
  EXPECT_EQ(dataset->ReadFrame(1).rgb(3, 5, 0), 10);  // PatternImage: red is 10 * frame
}

TEST_F(KittiDatasetTest, PrefersImage2AndConvertsPosesToCamera2) {
  const auto folder = WriteSequence({0, 2}, 2);
  // Frame 0: no rotation, t = (1, 2, 3). Frame 1: 90 degrees about z, same t.
  Write("poses.txt",
        "1 0 0 1 0 1 0 2 0 0 1 3\n"
        "0 -1 0 1 1 0 0 2 0 0 1 3\n");
  const auto dataset = OpenKittiDataset(folder, {});
  EXPECT_FALSE(dataset->info().grayscale);
  EXPECT_NE(dataset->info().calibration_source.find("P2"), std::string::npos);
  EXPECT_EQ(Intrinsics(dataset->info().calibration.input), Eigen::Vector4d(110, 105, 16, 12));
  EXPECT_NE(dataset->PeekFrame(0)->source.find("image_2"), std::string::npos);

  // world_from_cam2 = world_from_cam0 * [I | -t2], t2 = (0.05, 0.01, 0.02):
  // frame 0: (1, 2, 3) - t2; frame 1: (1, 2, 3) + Rz(90)(-t2) = (1 + 0.01, 2 - 0.05, 3 - 0.02).
  const std::optional<SE3d> first = dataset->PeekFrame(0)->world_from_cam;
  const std::optional<SE3d> second = dataset->PeekFrame(1)->world_from_cam;
  ASSERT_TRUE(first.has_value());
  ASSERT_TRUE(second.has_value());
  EXPECT_LE((first->translation() - Vec3d(0.95, 1.99, 2.98)).norm(), 1e-12);
  EXPECT_LE((second->translation() - Vec3d(1.01, 1.95, 2.98)).norm(), 1e-12);
  EXPECT_LE((first->rotation_matrix() - Mat3d::Identity()).norm(), 1e-12);
  Mat3d rz;
  rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_LE((second->rotation_matrix() - rz).norm(), 1e-12);
  ExpectPoseNear(dataset->ground_truth()[1].world_from_cam, *second, 0.0);
}

TEST_F(KittiDatasetTest, ConvertsGeneralPosesWithTheBaseline) {
  const auto folder = WriteSequence({2}, 3);
  Write("poses.txt", PoseLine(TestPose(0)) + PoseLine(TestPose(1)) + PoseLine(TestPose(2)));
  const auto dataset = OpenKittiDataset(folder, {});
  for (int i = 0; i < 3; ++i) {
    const SE3d expected = TestPose(i) * SE3d(SO3d(), -kCam2FromCam0);
    ExpectPoseNear(*dataset->PeekFrame(i)->world_from_cam, expected, 1e-12);
  }
}

TEST_F(KittiDatasetTest, ChoosesLeftCamerasFirst) {
  // image_2, else image_0, else image_3, else image_1.
  const auto chosen_source = [&](std::initializer_list<int> cameras) {
    std::filesystem::remove_all(dir_.path() / "sequences");
    const auto folder = WriteSequence(cameras, 1);
    return OpenKittiDataset(folder, {})->info().calibration_source;
  };
  EXPECT_NE(chosen_source({0, 1, 2, 3}).find("P2"), std::string::npos);
  EXPECT_NE(chosen_source({0, 1, 3}).find("P0"), std::string::npos);
  EXPECT_NE(chosen_source({1, 3}).find("P3"), std::string::npos);
  EXPECT_NE(chosen_source({1}).find("P1"), std::string::npos);
}

TEST_F(KittiDatasetTest, WithoutTimesFramesAreAtTenHertz) {
  const auto folder = WriteSequence({0}, 3);
  const auto dataset = OpenKittiDataset(folder, {});
  EXPECT_EQ(dataset->info().fps, kKittiDefaultFps);
  EXPECT_DOUBLE_EQ(dataset->PeekFrame(2)->timestamp, 0.2);

  DatasetOptions options;
  options.fps = 20;
  const auto fast = OpenKittiDataset(folder, options);
  EXPECT_EQ(fast->info().fps, 20.0);
  EXPECT_DOUBLE_EQ(fast->PeekFrame(2)->timestamp, 0.1);

  // With times.txt the rate option only sets the nominal rate.
  Write("times.txt", "0\n1\n2\n");
  const auto timed = OpenKittiDataset(folder, options);
  EXPECT_EQ(timed->info().fps, 20.0);
  EXPECT_DOUBLE_EQ(timed->PeekFrame(2)->timestamp, 2.0);
}

TEST_F(KittiDatasetTest, CalibrationOverrideReplacesCalibTxt) {
  const auto folder = WriteSequence({0}, 2, "");
  DatasetOptions options;
  options.calibration = dir_.WriteFile("camera.txt", PinholeCameraText(kWidth, kHeight)).string();
  const auto dataset = OpenKittiDataset(folder, options);
  EXPECT_EQ(dataset->info().calibration_source, options.calibration);
  EXPECT_EQ(Intrinsics(dataset->info().calibration.input)[0], 30.0);

  // Converting poses.txt to camera 2 still needs P2's offset from calib.txt.
  WriteSequence({2}, 2, "");
  Write("poses.txt", "1 0 0 1 0 1 0 2 0 0 1 3\n1 0 0 1 0 1 0 2 0 0 1 3\n");
  ExpectInputError([&] { OpenKittiDataset(folder, options); },
                   {PathOf("calib.txt"), "does not exist", "poses.txt"});
  Write("calib.txt", LabelledCalib());
  const auto converted = OpenKittiDataset(folder, options);
  EXPECT_EQ(Intrinsics(converted->info().calibration.input)[0], 30.0);
  EXPECT_LE(
      (converted->PeekFrame(0)->world_from_cam->translation() - Vec3d(0.95, 1.99, 2.98)).norm(),
      1e-12);
}

TEST_F(KittiDatasetTest, GroundTruthOverrideIsAssociatedByTimestamp) {
  const auto folder = WriteSequence({0}, 3);
  Write("times.txt", "0.0\n0.1\n0.2\n");
  // poses.txt is replaced by the override, even when malformed.
  Write("poses.txt", "not a pose\n");
  const auto gt_path = dir_.path() / "gt.txt";
  WriteTumTrajectory(gt_path, {{0.001, TestPose(0)}, {0.2, TestPose(2)}});
  DatasetOptions options;
  options.ground_truth = gt_path.string();
  const auto dataset = OpenKittiDataset(folder, options);
  EXPECT_EQ(dataset->info().ground_truth_source, gt_path.string());
  EXPECT_EQ(dataset->ground_truth().size(), 2u);
  ExpectPoseNear(*dataset->PeekFrame(0)->world_from_cam, TestPose(0), 1e-8);
  EXPECT_FALSE(dataset->PeekFrame(1)->world_from_cam.has_value());
  ExpectPoseNear(*dataset->PeekFrame(2)->world_from_cam, TestPose(2), 1e-8);
}

TEST_F(KittiDatasetTest, BadCalibNamesFileAndLine) {
  const auto folder = WriteSequence({2}, 1);
  const std::string calib = PathOf("calib.txt");
  const auto open = [&] { OpenKittiDataset(folder, {}); };

  Write("calib.txt", std::string("P0: ") + kP0 + "\nP1: 100 0 15.5 -54 0 100 11.5 0 0 0 1\n");
  ExpectInputError(open, {calib + ":2", "expected 12 numbers", "got 11"});
  Write("calib.txt", std::string("P0: ") + kP0 + "\nP2: 110 0 16 x 0 105 12 1.29 0 0 1 0.02\n");
  ExpectInputError(open, {calib + ":2", "'x'"});
  Write("calib.txt", std::string(kP0) + "\n" + kP1 + "\n1 2 3\n");
  ExpectInputError(open, {calib + ":3", "got 3"});
  Write("calib.txt", std::string("P0: ") + kP0 + "\nP1: " + kP1 + "\nP3: " + kP3 + "\n");
  ExpectInputError(open, {calib, "has no P2", "image_2"});
  Write("calib.txt", std::string(kP0) + "\n" + kP1 + "\n");
  ExpectInputError(open, {calib, "has no P2"});
  Write("calib.txt", "P2: 0 0 16 0 0 105 12 0 0 0 1 0\n");
  ExpectInputError(open, {calib + ":1", "P2", "fx"});
  Write("calib.txt", "P2: 110 0 16 0 0 -5 12 0 0 0 1 0\n");
  ExpectInputError(open, {calib + ":1", "fy"});
  Write("calib.txt", "P2: 110 0 16 0 0 105 12 0 0.1 0 1 0\n");
  ExpectInputError(open, {calib + ":1", "rectified"});
  Write("calib.txt", std::string("P0: ") + kP0 + "\n" + kP1 + "\n");
  ExpectInputError(open, {calib + ":2", "mixes"});
  Write("calib.txt", std::string("P2: ") + kP2 + "\nP2: " + kP2 + "\n");
  ExpectInputError(open, {calib + ":2", "twice", "line 1"});

  std::filesystem::remove(folder / "calib.txt");
  ExpectInputError(open, {calib, "does not exist", "--calib"});
}

TEST_F(KittiDatasetTest, BadTimesNameFileAndLine) {
  const auto folder = WriteSequence({0}, 3);
  const std::string times = PathOf("times.txt");
  const auto open = [&] { OpenKittiDataset(folder, {}); };
  Write("times.txt", "0.0\n0.1\n");
  ExpectInputError(open, {times, "2 timestamps for 3 images", "image_0"});
  Write("times.txt", "0.0\n0.2\n0.1\n");
  ExpectInputError(open, {times + ":3", "back in time"});
  Write("times.txt", "0.0\n0.1\n0.1\n");
  ExpectInputError(open, {times + ":3", "repeats"});
  Write("times.txt", "0.0\n0.1 0.2\n0.3\n");
  ExpectInputError(open, {times + ":2", "one timestamp"});
  Write("times.txt", "0.0\nabc\n0.3\n");
  ExpectInputError(open, {times + ":2", "'abc'"});
}

TEST_F(KittiDatasetTest, BadPosesNameFileAndLine) {
  const auto folder = WriteSequence({0}, 2);
  const std::string poses = PathOf("poses.txt");
  const auto open = [&] { OpenKittiDataset(folder, {}); };
  Write("poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n");
  ExpectInputError(open, {poses + ":2", "expected 12 numbers", "got 11"});
  Write("poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
  ExpectInputError(open, {poses, "1 poses for 2 images"});
  // Scaled by 2: determinant 8.
  Write("poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n2 0 0 0 0 2 0 0 0 0 2 0\n");
  ExpectInputError(open, {poses + ":2", "not a rotation"});
  // A reflection: determinant -1.
  Write("poses.txt", "-1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 0\n");
  ExpectInputError(open, {poses + ":1", "not a rotation"});
  // Determinant 1 but not orthonormal (a shear).
  Write("poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0.5 0 0 0 1 0 0 0 0 1 0\n");
  ExpectInputError(open, {poses + ":2", "not a rotation"});
}

TEST_F(KittiDatasetTest, NearlyOrthonormalPosesAreProjectedToRotations) {
  const auto folder = WriteSequence({0}, 1);
  // Printing round-off of 1e-7.
  Write("poses.txt", "1.0000001 1e-7 0 1 0 0.9999999 0 2 0 0 1 3\n");
  const SE3d pose = *OpenKittiDataset(folder, {})->PeekFrame(0)->world_from_cam;
  const Mat3d r = pose.rotation_matrix();
  EXPECT_LE((r.transpose() * r - Mat3d::Identity()).norm(), 1e-12);
  EXPECT_LE((r - Mat3d::Identity()).norm(), 1e-6);
  EXPECT_EQ(pose.translation(), Vec3d(1, 2, 3));
}

TEST_F(KittiDatasetTest, BadFolders) {
  const auto folder = WriteSequence({}, 0);
  ExpectInputError([&] { OpenKittiDataset(folder, {}); }, {folder.string(), "image_0/"});
  std::filesystem::create_directories(folder / "image_2");
  ExpectInputError([&] { OpenKittiDataset(folder, {}); }, {"image_2", "no images"});
}

TEST_F(KittiDatasetTest, LooksLikeKittiFolder) {
  const auto folder = dir_.path() / "sequences" / "00";
  EXPECT_FALSE(LooksLikeKittiFolder(folder));  // does not exist
  Write("calib.txt", LabelledCalib());
  EXPECT_FALSE(LooksLikeKittiFolder(folder));  // no image folder
  Write("image_1", "a file, not a folder");
  EXPECT_FALSE(LooksLikeKittiFolder(folder));
  std::filesystem::create_directories(folder / "image_3");
  EXPECT_TRUE(LooksLikeKittiFolder(folder));
  std::filesystem::remove(folder / "calib.txt");
  EXPECT_FALSE(LooksLikeKittiFolder(folder));
  // A DSO folder is not KITTI.
  dir_.WriteFile("dso/camera.txt", PinholeCameraText(kWidth, kHeight));
  std::filesystem::create_directories(dir_.path() / "dso" / "images");
  EXPECT_FALSE(LooksLikeKittiFolder(dir_.path() / "dso"));
}

}  // namespace
}  // namespace mgso::io
