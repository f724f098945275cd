#include "mgso/viewer/run_data.h"

#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include "mgso/geometry/sim3.h"
#include "mgso/testing/temp_dir.h"
#include "mgso/util/error.h"

namespace mgso::viewer {
namespace {
namespace fs = std::filesystem;

SE3d PoseAt(double t) {
  return SE3d(SO3d::Exp(Vec3d(0.1 * t, -0.2 * t, 0.05 * t * t)),
              Vec3d(std::sin(t), 0.3 * t, std::cos(2 * t)));
}

// The ground truth is the estimate seen through a similarity; aligned, it lies on the
// estimate, rotations included, and poses without an estimate are carried along.
TEST(RunData, GroundTruthIsAlignedOntoTheMapSegment) {
  const Sim3d gt_from_estimate(2.5, SO3d::Exp(Vec3d(0.3, -0.1, 0.7)), Vec3d(1, -2, 3));
  std::vector<PoseRecord> estimate;
  std::vector<io::TimedPose> ground_truth;
  for (int i = 0; i < 20; ++i) {
    const double t = 0.1 * i;
    const SE3d e = PoseAt(t);
    estimate.push_back({t, 0, e});
    ground_truth.push_back({t + 0.001, SE3d(gt_from_estimate.rotation() * e.rotation(),
                                            gt_from_estimate * e.translation())});
  }
  estimate.push_back({5.0, 1, PoseAt(9.0)});  // another segment: not used
  const std::vector<PoseRecord> aligned = AlignGroundTruth(ground_truth, estimate, 0, 0.01);
  ASSERT_EQ(aligned.size(), ground_truth.size());
  for (std::size_t i = 0; i < aligned.size(); ++i) {
    const SE3d& e = estimate[i].world_from_cam;
    EXPECT_LT((aligned[i].world_from_cam.translation() - e.translation()).norm(), 1e-9) << i;
    EXPECT_LT((aligned[i].world_from_cam.rotation().Inverse() * e.rotation()).Log().norm(), 1e-9);
  }
  EXPECT_TRUE(AlignGroundTruth(ground_truth, estimate, 0, 1e-4).empty());  // nothing matches
  EXPECT_TRUE(AlignGroundTruth({}, estimate, 0, 0.01).empty());
}

TEST(RunData, PointsAreSixteenBytesEach) {
  io::CloudPoint p;
  p.position = Vec3f(1.5f, -2.0f, 3.25f);
  p.rgb = {10, 20, 30};
  p.source = 3;
  const std::string bytes = PointsBinary({p, p});
  ASSERT_EQ(bytes.size(), 12u + 2 * 16);
  EXPECT_EQ(bytes.substr(0, 8), "MGSOPTS1");
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 8, 4);
  EXPECT_EQ(count, 2u);
  float y = 0;
  std::memcpy(&y, bytes.data() + 12 + 16 + 4, 4);
  EXPECT_EQ(y, -2.0f);
  EXPECT_EQ(static_cast<unsigned char>(bytes[12 + 14]), 30);
  EXPECT_EQ(static_cast<unsigned char>(bytes[12 + 15]), 3);
}

TEST(RunData, LoadsARunFolderAndNamesBrokenFiles) {
  testing::ScopedTempDir dir;
  const fs::path run = dir.path() / "run";
  fs::create_directories(run);
  EXPECT_THROW(LoadRunFolder(run), InputError);  // nothing of a run
  EXPECT_THROW(LoadRunFolder(dir.path() / "missing"), InputError);
  std::ofstream(run / "trajectory.txt") << "# segment 0\n1 0 0 0 0 0 0 1\n2 1 0 0 0 0 0 1\n";
  std::ofstream(run / "metrics.json")
      << R"({"map_segment": 0, "camera": {"width": 64, "height": 48, "fx": 50, "fy": 50, "cx": 31.5, "cy": 23.5},)"
      << R"( "dataset": "/data/seq", "frames": 12, "tracked_frames": 11, "mapping_iterations": 40, "stream_s": 0.4})";
  const RunData data = LoadRunFolder(run);
  EXPECT_EQ(data.dataset, "/data/seq");
  EXPECT_EQ(data.stats.frames_read, 12);
  EXPECT_EQ(data.stats.tracked, 11);
  EXPECT_EQ(data.stats.iterations, 40);
  EXPECT_DOUBLE_EQ(data.stats.elapsed_s, 0.4);
  EXPECT_EQ(data.title, "run");
  ASSERT_EQ(data.estimate.size(), 2u);
  EXPECT_EQ(data.estimate[1].world_from_cam.translation().x(), 1.0);
  ASSERT_TRUE(data.camera);
  EXPECT_EQ(data.camera->width, 64);
  EXPECT_EQ(data.map, nullptr);

  std::ofstream(run / "metrics.json") << R"({"camera": {"width": "x"}})";
  try {
    LoadRunFolder(run);
    ADD_FAILURE() << "a malformed camera was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.json"), std::string::npos) << e.what();
  }
  std::ofstream(run / "metrics.json") << "{}";
  std::ofstream(run / "map.ply") << "ply\nformat ascii 1.0\nelement vertex 1\n";
  EXPECT_THROW(LoadRunFolder(run), InputError);
}

}  // namespace
}  // namespace mgso::viewer
