#include "mgso/geometry/quaternion.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "mgso/geometry/so3.h"
#include "mgso/testing/lie_test_util.h"

namespace mgso {
namespace {

using testing::kPi;
using testing::MatrixNear;

// A quarter turn about z: (x, y, z, w) = (0, 0, sin(π/4), cos(π/4)).
const double kS = std::sin(kPi / 4);
const double kC = std::cos(kPi / 4);

TEST(Quaternion, TumOrderIsScalarLast) {
  const Quatd q = QuaternionFromXyzw(0.0, 0.0, kS, kC);
  EXPECT_TRUE(MatrixNear(q * Vec3d(1, 0, 0), Vec3d(0, 1, 0), 1e-15));
  EXPECT_TRUE(MatrixNear(QuaternionFromXyzw(Vec4d(0.0, 0.0, kS, kC)).coeffs(), q.coeffs(), 0.0));
  EXPECT_TRUE(MatrixNear(QuaternionToXyzw(q), Vec4d(0.0, 0.0, kS, kC), 1e-16));
}

TEST(Quaternion, EurocOrderIsScalarFirst) {
  const Quatd q = QuaternionFromWxyz(kC, 0.0, 0.0, kS);
  EXPECT_TRUE(MatrixNear(q * Vec3d(1, 0, 0), Vec3d(0, 1, 0), 1e-15));
  EXPECT_TRUE(MatrixNear(QuaternionFromWxyz(Vec4d(kC, 0.0, 0.0, kS)).coeffs(), q.coeffs(), 0.0));
  EXPECT_TRUE(MatrixNear(QuaternionToWxyz(q), Vec4d(kC, 0.0, 0.0, kS), 1e-16));
}

TEST(Quaternion, OrdersRoundTrip) {
  const Vec4d xyzw = Vec4d(0.1, -0.2, 0.3, 0.9).normalized();
  EXPECT_TRUE(MatrixNear(QuaternionToXyzw(QuaternionFromXyzw(xyzw)), xyzw, 1e-16));
  const Vec4d wxyz(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
  EXPECT_TRUE(MatrixNear(QuaternionToWxyz(QuaternionFromWxyz(wxyz)), wxyz, 1e-16));
  EXPECT_TRUE(
      MatrixNear(QuaternionFromXyzw(xyzw).coeffs(), QuaternionFromWxyz(wxyz).coeffs(), 0.0));
}

TEST(Quaternion, ReadingNormalizes) {
  // Files write quaternions rounded to a few digits; a non-unit one must not scale points.
  const Quatd q = QuaternionFromXyzw(0.0, 0.0, 0.7071, 0.7071);
  EXPECT_NEAR(q.norm(), 1.0, 1e-16);
  EXPECT_NEAR(QuaternionFromWxyz(2.0, 0.0, 0.0, 0.0).w(), 1.0, 0.0);
  EXPECT_THROW(QuaternionFromXyzw(0.0, 0.0, 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(QuaternionFromWxyz(std::nan(""), 0.0, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(NormalizedQuaternion(Quatd(std::numeric_limits<double>::infinity(), 0.0, 0.0, 0.0)),
               std::invalid_argument);
}

TEST(Quaternion, CanonicalHasNonNegativeScalarAndSameRotation) {
  const Quatd q = QuaternionFromXyzw(0.1, -0.2, 0.3, -0.9);
  const Quatd c = CanonicalQuaternion(q);
  EXPECT_GE(c.w(), 0.0);
  EXPECT_TRUE(MatrixNear(c.coeffs(), Eigen::Vector4d(-q.coeffs()), 0.0));
  EXPECT_TRUE(MatrixNear(c.toRotationMatrix(), q.toRotationMatrix(), 1e-15));
  EXPECT_TRUE(MatrixNear(CanonicalQuaternion(c).coeffs(), c.coeffs(), 0.0));
  // A half turn (w = 0): the first non-zero vector entry is made positive.
  EXPECT_TRUE(MatrixNear(CanonicalQuaternion(Quatd(0.0, -1.0, 0.0, 0.0)).coeffs(),
                         Vec4d(1.0, 0.0, 0.0, 0.0), 0.0));
  EXPECT_TRUE(MatrixNear(CanonicalQuaternion(Quatd(0.0, 0.0, -0.6, 0.8)).coeffs(),
                         Vec4d(0.0, 0.6, -0.8, 0.0), 0.0));
}

TEST(Quaternion, AgreesWithSO3) {
  const Quatd q = QuaternionFromWxyz(0.9, 0.1, -0.2, 0.3);
  const SO3d r = SO3d::FromQuaternion(q);
  EXPECT_TRUE(MatrixNear(r.matrix(), q.toRotationMatrix(), 1e-15));
}

}  // namespace
}  // namespace mgso
