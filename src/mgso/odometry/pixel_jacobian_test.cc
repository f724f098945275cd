#include "mgso/odometry/pixel_jacobian.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mgso/geometry/se3.h"
#include "mgso/odometry/pattern_lanes.h"
#include "mgso/testing/numeric_diff.h"

namespace mgso::odometry {
namespace {

constexpr double kFx = 420.0, kFy = 380.0, kCx = 160.0, kCy = 120.0;

Vec2d Project(const Vec3d& p) { return {kFx * p.x() / p.z() + kCx, kFy * p.y() / p.z() + kCy}; }

// A smooth image, so that its derivatives are exact.
double Intensity(const Vec2d& x) {
  return 100.0 + 20.0 * std::sin(0.05 * x.x()) * std::cos(0.07 * x.y());
}
Vec2d IntensityGradient(const Vec2d& x) {
  return {20.0 * 0.05 * std::cos(0.05 * x.x()) * std::cos(0.07 * x.y()),
          -20.0 * 0.07 * std::sin(0.05 * x.x()) * std::sin(0.07 * x.y())};
}

// Points in front of the camera at several depths and off-axis positions, and a pose.
const std::vector<Vec3d>& Points() {
  static const std::vector<Vec3d> points = {
      {0.0, 0.0, 2.0}, {0.7, -0.4, 1.5}, {-1.2, 0.9, 3.5}, {0.3, 1.1, 0.8}};
  return points;
}

TEST(PixelJacobian, PixelFromPoseMatchesFiniteDifferencesOfTheLeftIncrement) {
  for (const Vec3d& p : Points()) {
    const auto pixel_at = [&](const Eigen::VectorXd& xi) {
      return Eigen::VectorXd(Project(SE3d::Exp(xi.head<6>()) * p));
    };
    const Eigen::MatrixXd numeric = testing::NumericJacobian(pixel_at, Eigen::VectorXd::Zero(6));
    const Eigen::Matrix<double, 2, 6> analytic =
        PixelFromPoseJacobian(kFx, kFy, p.x() / p.z(), p.y() / p.z(), 1.0 / p.z());
    EXPECT_LT((analytic - numeric).norm(), 1e-6 * (1.0 + numeric.norm())) << p.transpose();
  }
}

TEST(PixelJacobian, IntensityFromPoseIsTheGradientTimesThePixelJacobian) {
  for (const Vec3d& p : Points()) {
    const auto intensity_at = [&](const Eigen::VectorXd& xi) {
      return Eigen::VectorXd::Constant(1, Intensity(Project(SE3d::Exp(xi.head<6>()) * p)));
    };
    const Eigen::MatrixXd numeric =
        testing::NumericJacobian(intensity_at, Eigen::VectorXd::Zero(6));
    const Vec2d g = IntensityGradient(Project(p));
    const std::array<double, 6> analytic =
        IntensityFromPoseRow(kFx * g.x(), kFy * g.y(), p.x() / p.z(), p.y() / p.z(), 1.0 / p.z());
    for (int k = 0; k < 6; ++k) {
      EXPECT_NEAR(analytic[k], numeric(0, k), 1e-6 * (1.0 + numeric.norm())) << k;
    }
  }
}

// The SIMD form (one pattern pixel per lane) computes what the scalar form does, lane by lane
// (to rounding: the compiler may fuse multiply-adds differently in the two).
TEST(PixelJacobian, IntensityRowInLanesEqualsTheScalarRow) {
  lanes::F8 gx, gy, u, v, rho;
  for (int j = 0; j < 8; ++j) {
    gx[j] = 3.0f - 0.7f * j;
    gy[j] = -1.5f + 0.4f * j;
    u[j] = -0.3f + 0.08f * j;
    v[j] = 0.2f - 0.05f * j;
    rho[j] = 0.5f + 0.1f * j;
  }
  const std::array<lanes::F8, 6> vector = IntensityFromPoseRow(gx, gy, u, v, rho);
  for (int j = 0; j < 8; ++j) {
    const std::array<float, 6> scalar = IntensityFromPoseRow(gx[j], gy[j], u[j], v[j], rho[j]);
    for (int k = 0; k < 6; ++k)
      EXPECT_FLOAT_EQ(vector[k][j], scalar[k]) << "lane " << j << ", " << k;
  }
}

}  // namespace
}  // namespace mgso::odometry
