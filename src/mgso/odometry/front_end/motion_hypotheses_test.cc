#include "mgso/odometry/front_end/motion_hypotheses.h"

#include <gtest/gtest.h>

namespace mgso::odometry {
namespace {

SE3d Pose(double tx, double ty, double tz, double wx, double wy, double wz) {
  return SE3d(SO3d::Exp(Vec3d(wx, wy, wz)), Vec3d(tx, ty, tz));
}

double Distance(const SE3d& a, const SE3d& b) { return (a.Inverse() * b).Log().norm(); }

TEST(MotionHypotheses, WithoutHistoryOnlyIdentity) {
  const auto tries = MakeMotionHypotheses(Pose(1, 2, 3, 0, 0, 0), std::nullopt, std::nullopt);
  ASSERT_EQ(tries.size(), 1u);
  EXPECT_LT(Distance(tries[0], SE3d()), 1e-12);
}

TEST(MotionHypotheses, DsoOrderAndConstantVelocity) {
  const SE3d world_from_ref = Pose(0.1, 0, 0, 0, 0.1, 0);
  const SE3d step = Pose(0.02, -0.01, 0.03, 0.01, -0.02, 0.005);  // prelast_from_last
  const SE3d world_from_prelast = Pose(0.5, 0.2, -0.1, 0.05, 0.2, -0.1);
  const SE3d world_from_last = world_from_prelast * step;
  const auto tries = MakeMotionHypotheses(world_from_ref, world_from_last, world_from_prelast);
  ASSERT_EQ(tries.size(), 31u);  // 5 + 26 rotations
  // Constant velocity: the new frame is one more step after the last.
  const SE3d world_from_new = world_from_last * step;
  EXPECT_LT(Distance(tries[0], world_from_new.Inverse() * world_from_ref), 1e-12);
  // Double motion, half motion, no motion, no motion since the keyframe.
  EXPECT_LT(Distance(tries[1], (world_from_new * step).Inverse() * world_from_ref), 1e-12);
  const SE3d half = SE3d::Exp(0.5 * step.Log());
  EXPECT_LT(Distance(tries[2], (world_from_last * half).Inverse() * world_from_ref), 1e-12);
  EXPECT_LT(Distance(tries[3], world_from_last.Inverse() * world_from_ref), 1e-12);
  EXPECT_LT(Distance(tries[4], SE3d()), 1e-12);
  // The rotations: all distinct, all the same small angle away from constant velocity
  // (2·atan(0.02·√k) for k = 1, 2 or 3 non-zero quaternion parts), no translation change.
  for (std::size_t i = 5; i < tries.size(); ++i) {
    const SE3d delta = tries[0].Inverse() * tries[i];
    EXPECT_LT(delta.translation().norm(), 1e-12);
    const double angle = delta.rotation().Log().norm();
    EXPECT_GT(angle, 2 * std::atan(0.02) - 1e-9);
    EXPECT_LT(angle, 2 * std::atan(0.02 * std::sqrt(3.0)) + 1e-9);
    for (std::size_t j = 5; j < i; ++j) EXPECT_GT(Distance(tries[i], tries[j]), 1e-3);
  }
}

}  // namespace
}  // namespace mgso::odometry
