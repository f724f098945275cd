#include "mgso/synth/trajectory.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mgso/testing/synth_test_util.h"

namespace mgso::synth {
namespace {

using testing::CachedScene;

double RotationDistanceDeg(const SE3d& a, const SE3d& b) {
  return (a.rotation().Inverse() * b.rotation()).Log().norm() * 180.0 / 3.14159265358979;
}

TEST(Trajectory, LoopsBackToItsStart) {
  const Scene& scene = CachedScene("room");
  const int frames = 300;
  const double fps = 30.0;
  const LoopTrajectory loop = MakeLoopTrajectory(scene, {}, frames / fps, 0);
  // One period later the pose is the same (every component is a harmonic of the period).
  const SE3d start = loop.WorldFromCam(0.0);
  const SE3d end = loop.WorldFromCam(loop.period());
  EXPECT_LT((start.translation() - end.translation()).norm(), 1e-9);
  EXPECT_LT(RotationDistanceDeg(start, end), 1e-7);
  // So the last frame is one frame step away from the first.
  const std::vector<io::TimedPose> poses = SampleTrajectory(loop, frames, fps, 1.0);
  ASSERT_EQ(poses.size(), 300u);
  EXPECT_DOUBLE_EQ(poses.front().timestamp, 1.0);
  const TrajectoryOptions defaults;
  EXPECT_LT((poses.back().world_from_cam.translation() - start.translation()).norm(),
            defaults.max_speed_m_s / fps);
  EXPECT_LT(RotationDistanceDeg(poses.back().world_from_cam, start),
            defaults.max_angular_speed_deg_s / fps);
}

TEST(Trajectory, RespectsSpeedClearanceAndViewLimits) {
  for (const char* name : {"room", "office"}) {
    const Scene& scene = CachedScene(name);
    for (const std::uint64_t seed : {0u, 1u, 2u}) {
      const TrajectoryOptions options;
      const LoopTrajectory loop = MakeLoopTrajectory(scene, options, 10.0, seed);
      const TrajectoryStats stats = MeasureTrajectory(loop, scene, 6000);
      EXPECT_LE(stats.max_speed_m_s, options.max_speed_m_s) << name << " " << seed;
      EXPECT_LE(stats.max_angular_speed_deg_s, options.max_angular_speed_deg_s) << name;
      EXPECT_GE(stats.min_clearance_m, options.min_clearance_m) << name << " " << seed;
      EXPECT_GE(stats.min_view_depth_m, options.min_view_depth_m) << name << " " << seed;
      // Hand-held motion that goes somewhere: a few metres in 10 s.
      EXPECT_GT(stats.path_length_m, 1.0) << name << " " << seed;
      EXPECT_LT(stats.path_length_m, 6.0) << name << " " << seed;
      // Moving, and turning enough to see different parts of the scene.
      EXPECT_GT(stats.max_speed_m_s, 0.1);
      EXPECT_GT(stats.max_angular_speed_deg_s, 5.0);
    }
  }
}

TEST(Trajectory, IsDeterministicPerSeed) {
  const Scene& scene = CachedScene("office");
  const auto a = MakeTrajectory(scene, {}, 60, 30.0, 5);
  const auto b = MakeTrajectory(scene, {}, 60, 30.0, 5);
  const auto c = MakeTrajectory(scene, {}, 60, 30.0, 6);
  ASSERT_EQ(a.size(), 60u);
  double max_same = 0.0;
  double max_other = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    max_same = std::max(
        max_same,
        (a[i].world_from_cam.matrix() - b[i].world_from_cam.matrix()).cwiseAbs().maxCoeff());
    max_other = std::max(
        max_other, (a[i].world_from_cam.translation() - c[i].world_from_cam.translation()).norm());
  }
  EXPECT_EQ(max_same, 0.0);
  EXPECT_GT(max_other, 0.05);
}

TEST(Trajectory, ShortSequencesStillLoopWithinTheLimits) {
  const Scene& scene = CachedScene("room");
  const TrajectoryOptions options;
  const LoopTrajectory loop = MakeLoopTrajectory(scene, options, 1.0, 3);  // 30 frames
  const TrajectoryStats stats = MeasureTrajectory(loop, scene, 2000);
  EXPECT_LE(stats.max_speed_m_s, options.max_speed_m_s);
  EXPECT_LE(stats.max_angular_speed_deg_s, options.max_angular_speed_deg_s);
  EXPECT_LT((loop.Position(0.0) - loop.Position(1.0)).norm(), 1e-9);
}

TEST(Trajectory, CameraAxesAreOpenCvs) {
  // Yaw 0, pitch 0: looking along world +x with x right (world −y) and y down (world −z).
  const Mat3d r = WorldFromCamRotation(0.0, 0.0, 0.0);
  EXPECT_TRUE(r.col(2).isApprox(Vec3d::UnitX()));
  EXPECT_TRUE(r.col(0).isApprox(-Vec3d::UnitY()));
  EXPECT_TRUE(r.col(1).isApprox(-Vec3d::UnitZ()));
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  // Positive pitch looks up.
  EXPECT_GT(WorldFromCamRotation(0.3, 0.2, 0.1).col(2).z(), 0.0);
}

TEST(Trajectory, ImpossibleConstraintsAreAnInputError) {
  const Scene& scene = CachedScene("room");
  TrajectoryOptions options;
  options.min_clearance_m = 3.0;  // farther than any point of the room is from its walls
  options.max_attempts = 5;
  EXPECT_THROW(MakeLoopTrajectory(scene, options, 10.0, 0), InputError);
  options = {};
  options.max_speed_m_s = -1.0;
  EXPECT_THROW(MakeLoopTrajectory(scene, options, 10.0, 0), InputError);
}

}  // namespace
}  // namespace mgso::synth
