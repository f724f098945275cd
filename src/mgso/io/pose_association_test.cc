#include "mgso/io/pose_association.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mgso/testing/dataset_test_util.h"

namespace mgso::io {
namespace {

using testing::ExpectPoseNear;
using testing::TestPose;

TEST(FindNearestTimestamp, PicksTheNearestWithinTolerance) {
  const std::vector<double> times = {1.0, 2.0, 3.0};
  EXPECT_EQ(FindNearestTimestamp(times, 2.2, 0.5), 1u);
  EXPECT_EQ(FindNearestTimestamp(times, 2.7, 0.5), 2u);
  EXPECT_EQ(FindNearestTimestamp(times, 0.6, 0.5), 0u);
  EXPECT_EQ(FindNearestTimestamp(times, 2.5, 0.5), 1u);  // a tie goes to the earlier one
  EXPECT_FALSE(FindNearestTimestamp(times, 3.6, 0.5).has_value());
  EXPECT_FALSE(FindNearestTimestamp({}, 1.0, 0.5).has_value());
}

TEST(InterpolatePose, IsLinearInTranslationAndSlerpInRotation) {
  const SE3d a(SO3d::Identity(), Vec3d(0, 0, 0));
  const SE3d b(SO3d::Exp(Vec3d(0, 0, M_PI / 2)), Vec3d(2, 4, -6));
  const SE3d mid = InterpolatePose(a, b, 0.25);
  EXPECT_NEAR((mid.translation() - Vec3d(0.5, 1, -1.5)).norm(), 0, 1e-12);
  // A quarter of the way along a 90° turn about z is 22.5° about z.
  const Mat3d expected = Eigen::AngleAxisd(M_PI / 8, Vec3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR((mid.rotation_matrix() - expected).norm(), 0, 1e-12);
}

TEST(AssociatePose, ReturnsAnExactMatchUnchanged) {
  const std::vector<TimedPose> trajectory = {{1.0, TestPose(0)}, {1.005, TestPose(1)}};
  const auto pose = AssociatePose(trajectory, 1.005, 0.02, PoseAssociation::kInterpolate);
  ASSERT_TRUE(pose.has_value());
  EXPECT_EQ(pose->translation(), TestPose(1).translation());
  EXPECT_EQ(pose->unit_quaternion().coeffs(), TestPose(1).unit_quaternion().coeffs());
}

TEST(AssociatePose, InterpolatesBetweenNeighboursWithinTolerance) {
  const std::vector<TimedPose> trajectory = {{1.0, TestPose(0)}, {1.01, TestPose(1)}};
  const auto pose = AssociatePose(trajectory, 1.0075, 0.02, PoseAssociation::kInterpolate);
  ASSERT_TRUE(pose.has_value());
  ExpectPoseNear(*pose, InterpolatePose(TestPose(0), TestPose(1), 0.75), 1e-9);
  // The nearest mode takes the later pose.
  const auto nearest = AssociatePose(trajectory, 1.0075, 0.02, PoseAssociation::kNearest);
  ExpectPoseNear(*nearest, TestPose(1), 0);
}

TEST(AssociatePose, FallsBackToTheNearestWhenOneNeighbourIsTooFar) {
  const std::vector<TimedPose> trajectory = {{1.0, TestPose(0)}, {2.0, TestPose(1)}};
  const auto pose = AssociatePose(trajectory, 1.01, 0.02, PoseAssociation::kInterpolate);
  ASSERT_TRUE(pose.has_value());
  ExpectPoseNear(*pose, TestPose(0), 0);
  EXPECT_FALSE(AssociatePose(trajectory, 1.5, 0.02, PoseAssociation::kInterpolate));
  EXPECT_FALSE(AssociatePose(trajectory, 0.9, 0.02, PoseAssociation::kNearest));
  EXPECT_FALSE(AssociatePose({}, 1.0, 0.02, PoseAssociation::kNearest));
}

TEST(AssociatePose, KeepsPrecisionAtEurocTimestamps) {
  // 1.4e9 s: a double resolves ~0.24 µs; 5 ms steps must still interpolate accurately.
  const double t0 = 1403715274.312143104;
  const std::vector<TimedPose> trajectory = {{t0, TestPose(0)}, {t0 + 0.005, TestPose(1)}};
  const auto pose = AssociatePose(trajectory, t0 + 0.0025, 0.02, PoseAssociation::kInterpolate);
  ASSERT_TRUE(pose.has_value());
  ExpectPoseNear(*pose, InterpolatePose(TestPose(0), TestPose(1), 0.5), 1e-6);
}

}  // namespace
}  // namespace mgso::io
