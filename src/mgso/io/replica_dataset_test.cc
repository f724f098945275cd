#include "mgso/io/replica_dataset.h"

#include <cstdio>
#include <sstream>

#include <gtest/gtest.h>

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

constexpr int kReplicaWidth = 24;
constexpr int kReplicaHeight = 16;

std::string Numbered(const char* prefix, int i, const char* extension) {
  char name[64];
  std::snprintf(name, sizeof(name), "%s%06d%s", prefix, i, extension);
  return name;
}

// One row-major camera-to-world matrix per line.
std::string TrajectoryLine(const SE3d& pose) { return testing::PoseMatrixLine(pose, 4); }

class ReplicaDatasetTest : public ::testing::Test {
 protected:
  std::filesystem::path WriteSequence(int frames, int poses, bool with_camera = true) {
    auto folder = dir_.path() / "room0";
    if (with_camera)
      dir_.WriteFile("room0/camera.txt", PinholeCameraText(kReplicaWidth, kReplicaHeight));
    for (int i = 0; i < frames; ++i) {
      WritePatternImage(folder / "results" / Numbered("frame", i, ".jpg"), kReplicaWidth,
                        kReplicaHeight, i);
      WriteImage(
          folder / "results" / Numbered("depth", i, ".png"),
          ImageU16(kReplicaWidth, kReplicaHeight, static_cast<std::uint16_t>(6553.5 * (1 + i))));
    }
    std::string trajectory;
    for (int i = 0; i < poses; ++i) trajectory += TrajectoryLine(TestPose(i));
    dir_.WriteFile("room0/traj.txt", trajectory);
    return folder;
  }

  ::mgso::testing::ScopedTempDir dir_;
};

TEST_F(ReplicaDatasetTest, ReadsFramesPosesAndDepth) {
  const auto folder = WriteSequence(3, 3);
  const auto dataset = OpenDataset(folder);
  const SequenceInfo& info = dataset->info();
  EXPECT_EQ(info.format, "replica");
  EXPECT_EQ(info.name, "room0");
  EXPECT_EQ(info.fps, 30.0);
  EXPECT_EQ(info.depth_scale, 6553.5);
  ASSERT_EQ(dataset->size(), 3);
  ASSERT_EQ(dataset->ground_truth().size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const Frame frame = dataset->ReadFrame(i);
    EXPECT_DOUBLE_EQ(frame.timestamp, i / 30.0);
    EXPECT_NEAR(frame.rgb(3, 3, 0), 10 * i, 3);  // JPEG
    ASSERT_TRUE(frame.world_from_cam.has_value());
    ExpectPoseNear(*frame.world_from_cam, TestPose(i), 1e-12);
    const auto depth = dataset->ReadDepth(i);
    ASSERT_TRUE(depth.has_value());
    // round(6553.5 (1 + i)) / 6553.5 metres.
    EXPECT_NEAR((*depth)(5, 5), 1.0 + i, 1e-4);
  }
}

TEST_F(ReplicaDatasetTest, DefaultsToNiceSlamIntrinsics) {
  const CameraCalibration calibration = ReplicaDefaultCalibration();
  EXPECT_TRUE(IsPinhole(calibration.input));
  EXPECT_EQ(Params(calibration.input), (std::vector<double>{600, 600, 599.5, 339.5}));
  EXPECT_EQ(calibration.input.width, 1200);
  EXPECT_EQ(calibration.input.height, 680);
  EXPECT_EQ(calibration.output, UndistortSpec::None(1200, 680));

  const auto folder = dir_.path() / "office0";
  WritePatternImage(folder / "results/frame000000.jpg", 1200, 680, 0);
  dir_.WriteFile("office0/traj.txt", TrajectoryLine(TestPose(0)));
  const auto dataset = OpenReplicaDataset(folder, {});
  EXPECT_EQ(Params(dataset->info().calibration.input), Params(calibration.input));
  EXPECT_FALSE(dataset->ReadDepth(0).has_value());
}

TEST_F(ReplicaDatasetTest, ExtraPosesAreKeptAsGroundTruth) {
  const auto folder = WriteSequence(2, 4);
  const auto dataset = OpenReplicaDataset(folder, {});
  EXPECT_EQ(dataset->size(), 2);
  EXPECT_EQ(dataset->ground_truth().size(), 4u);
}

TEST_F(ReplicaDatasetTest, BadInputNamesFileAndLine) {
  auto folder = WriteSequence(3, 2);
  const std::string trajectory = (folder / "traj.txt").string();
  ExpectInputError([&] { OpenReplicaDataset(folder, {}); }, {trajectory, "2 poses for 3 frames"});

  dir_.WriteFile("room0/traj.txt",
                 TrajectoryLine(TestPose(0)) + "1 0 0 0 0 1 0 0\n" + TrajectoryLine(TestPose(2)));
  ExpectInputError([&] { OpenReplicaDataset(folder, {}); }, {trajectory + ":2", "16"});

  SE3d pose = TestPose(1);
  std::string skewed = TrajectoryLine(pose);
  skewed.replace(0, skewed.find(' '), "2");  // scales the first rotation entry
  dir_.WriteFile("room0/traj.txt",
                 TrajectoryLine(TestPose(0)) + skewed + TrajectoryLine(TestPose(2)));
  ExpectInputError([&] { OpenReplicaDataset(folder, {}); }, {trajectory + ":2", "rigid"});

  dir_.WriteFile("room0/traj.txt", TrajectoryLine(TestPose(0)) + TrajectoryLine(TestPose(1)) +
                                       TrajectoryLine(TestPose(2)));
  std::filesystem::remove(folder / "results/frame000001.jpg");
  ExpectInputError([&] { OpenReplicaDataset(folder, {}); }, {"frame000001.jpg", "missing"});
}

}  // namespace
}  // namespace mgso::io
