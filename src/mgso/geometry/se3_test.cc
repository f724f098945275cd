#include "mgso/geometry/se3.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "mgso/testing/lie_test_util.h"
#include "mgso/testing/numeric_diff.h"

namespace mgso {
namespace {

using testing::kPi;
using testing::MatrixNear;
using testing::NumericJacobian;
using testing::RandomLie;

const std::vector<double> kAnglesWithZero = {0.0,    1e-9, 1e-6,   1e-3, 0.05, 0.0999, 0.1001,
                                             0.9999, 1.0,  1.0001, 2.0,  2.5,  3.0};

Vec6d Tangent(const Vec3d& upsilon, const Vec3d& omega) {
  Vec6d xi;
  xi << upsilon, omega;
  return xi;
}

TEST(SE3, TangentIsTranslationFirst) {
  const Vec6d xi = Tangent(Vec3d(1, 2, 3), Vec3d::Zero());
  const SE3d t = SE3d::Exp(xi);
  EXPECT_TRUE(MatrixNear(t.translation(), Vec3d(1, 2, 3), 0.0));
  EXPECT_TRUE(MatrixNear(t.rotation_matrix(), Mat3d::Identity(), 0.0));
  const SE3d r = SE3d::Exp(Tangent(Vec3d::Zero(), Vec3d(0, 0, kPi / 2)));
  EXPECT_TRUE(MatrixNear(r * Vec3d(1, 0, 0), Vec3d(0, 1, 0), 1e-15));
}

TEST(SE3, ExpMatchesMatrixExponential) {
  RandomLie random(21);
  for (double theta : kAnglesWithZero) {
    const Vec6d xi = Tangent(random.Vector3(2.0), theta * random.UnitVector());
    const Mat4d expected = SE3d::Hat(xi).exp();
    EXPECT_TRUE(MatrixNear(SE3d::Exp(xi).matrix(), expected, 1e-14)) << "theta " << theta;
  }
  for (int i = 0; i < 50; ++i) {
    const Vec6d xi = random.SE3Tangent(kPi);
    EXPECT_TRUE(MatrixNear(SE3d::Exp(xi).matrix(), Mat4d(SE3d::Hat(xi).exp()), 1e-13));
  }
}

TEST(SE3, LogInvertsExpAtRandomTangents) {
  RandomLie random(22);
  for (int i = 0; i < 200; ++i) {
    const Vec6d xi = random.SE3Tangent(3.1);
    EXPECT_TRUE(MatrixNear(SE3d::Exp(xi).Log(), xi, 1e-12));
    const SE3d t = random.RandomSE3();
    EXPECT_TRUE(MatrixNear(SE3d::Exp(t.Log()).matrix(), t.matrix(), 1e-14));
  }
}

TEST(SE3, LogInvertsExpAtTinyAngles) {
  RandomLie random(23);
  for (double theta : {0.0, 1e-15, 1e-12, 1e-9, 1e-6, 1e-4}) {
    const Vec6d xi = Tangent(random.Vector3(2.0), theta * random.UnitVector());
    const Vec6d log = SE3d::Exp(xi).Log();
    EXPECT_TRUE(MatrixNear(log.head<3>(), xi.head<3>(), 1e-15)) << "theta " << theta;
    EXPECT_LE((log.tail<3>() - xi.tail<3>()).norm(), 1e-15 * theta) << "theta " << theta;
  }
}

TEST(SE3, LogInvertsExpNearPi) {
  RandomLie random(24);
  for (int i = 0; i < 20; ++i) {
    const Vec3d axis = random.UnitVector();
    const Vec3d upsilon = random.Vector3(2.0);
    for (double theta : {kPi - 1e-3, kPi - 1e-6, kPi}) {
      const Vec6d xi = Tangent(upsilon, theta * axis);
      const SE3d t = SE3d::Exp(xi);
      const Vec6d log = t.Log();
      EXPECT_LE(log.tail<3>().norm(), kPi + 1e-15);
      EXPECT_TRUE(MatrixNear(SE3d::Exp(log).matrix(), t.matrix(), 1e-14)) << "theta " << theta;
      // At exactly π the rotation vector may come back negated (same rotation); υ then differs
      // too, so compare transforms there and tangents below π.
      if (theta < kPi) {
        EXPECT_TRUE(MatrixNear(log, xi, 1e-12)) << "theta " << theta;
      }
    }
  }
}

TEST(SE3, HatAndVeeAreInverse) {
  RandomLie random(25);
  const Vec6d xi = random.SE3Tangent();
  EXPECT_TRUE(MatrixNear(SE3d::Vee(SE3d::Hat(xi)), xi, 0.0));
  const Mat4d hat = SE3d::Hat(xi);
  EXPECT_TRUE(MatrixNear(hat.topRightCorner<3, 1>(), xi.head<3>(), 0.0));
  EXPECT_TRUE(MatrixNear(hat.row(3), Eigen::RowVector4d::Zero(), 0.0));
}

TEST(SE3, GroupOperationsMatchMatrices) {
  RandomLie random(26);
  for (int i = 0; i < 20; ++i) {
    const SE3d a = random.RandomSE3();
    const SE3d b = random.RandomSE3();
    const Vec3d p = random.Vector3();
    EXPECT_TRUE(MatrixNear((a * b).matrix(), Mat4d(a.matrix() * b.matrix()), 1e-14));
    EXPECT_TRUE(MatrixNear(a.Inverse().matrix(), Mat4d(a.matrix().inverse()), 1e-14));
    EXPECT_TRUE(MatrixNear((a * a.Inverse()).matrix(), Mat4d::Identity(), 1e-14));
    EXPECT_TRUE(MatrixNear(a * p, Vec3d((a.matrix() * p.homogeneous()).head<3>()), 1e-14));
    EXPECT_TRUE(MatrixNear(a.matrix3x4(), a.matrix().topRows<3>(), 0.0));
    SE3d c = a;
    c *= b;
    EXPECT_TRUE(MatrixNear(c.matrix(), (a * b).matrix(), 0.0));
  }
}

TEST(SE3, FromMatrixRoundTripsAndSetters) {
  RandomLie random(27);
  const SE3d t = random.RandomSE3();
  EXPECT_TRUE(MatrixNear(SE3d::FromMatrix(t.matrix()).matrix(), t.matrix(), 1e-15));
  EXPECT_TRUE(MatrixNear(SE3d::FromMatrix3x4(t.matrix3x4()).matrix(), t.matrix(), 1e-15));
  SE3d u;
  EXPECT_TRUE(MatrixNear(u.matrix(), Mat4d::Identity(), 0.0));
  u.set_rotation(t.rotation());
  u.set_translation(t.translation());
  EXPECT_TRUE(MatrixNear(u.matrix(), t.matrix(), 0.0));
  EXPECT_TRUE(MatrixNear(SE3d::Identity().Log(), Vec6d::Zero(), 0.0));
}

TEST(SE3, AdjointConjugatesTangents) {
  RandomLie random(28);
  for (int i = 0; i < 20; ++i) {
    const SE3d t = random.RandomSE3();
    const SE3d u = random.RandomSE3();
    const Vec6d xi = random.SE3Tangent(2.0);
    EXPECT_TRUE(MatrixNear(SE3d::Exp(t.Adjoint() * xi).matrix(),
                           (t * SE3d::Exp(xi) * t.Inverse()).matrix(), 1e-13));
    EXPECT_TRUE(MatrixNear(Mat4d(t.matrix() * SE3d::Hat(xi) * t.Inverse().matrix()),
                           SE3d::Hat(t.Adjoint() * xi), 1e-14));
    EXPECT_TRUE(MatrixNear((t * u).Adjoint(), Mat6d(t.Adjoint() * u.Adjoint()), 1e-14));
    EXPECT_TRUE(MatrixNear(t.Inverse().Adjoint(), Mat6d(t.Adjoint().inverse()), 1e-13));
  }
}

TEST(SE3, ActionJacobianMatchesFiniteDifferences) {
  RandomLie random(29);
  for (int i = 0; i < 10; ++i) {
    const SE3d t = random.RandomSE3();
    const Vec3d p = random.Vector3(3.0);
    const Eigen::MatrixXd numeric = NumericJacobian(
        [&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return SE3d::Exp(Vec6d(d)) * t * p; },
        Eigen::VectorXd::Zero(6));
    const Mat36d analytic = SE3d::ActionJacobian(t * p);
    EXPECT_TRUE(MatrixNear(analytic, numeric, 1e-8));
    EXPECT_TRUE(MatrixNear(analytic.leftCols<3>(), Mat3d::Identity(), 0.0));
    EXPECT_TRUE(MatrixNear(analytic.rightCols<3>(), Mat3d(-Hat(t * p)), 0.0));
  }
}

TEST(SE3, LeftAndRightJacobiansMatchFiniteDifferences) {
  RandomLie random(30);
  for (double theta : kAnglesWithZero) {
    const Vec6d xi = Tangent(random.Vector3(2.0), theta * random.UnitVector());
    const SE3d t = SE3d::Exp(xi);
    // Exp(ξ + δ) ≈ Exp(Jl δ) Exp(ξ) ≈ Exp(ξ) Exp(Jr δ).
    const Eigen::MatrixXd jl = NumericJacobian(
        [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
          return (SE3d::Exp(xi + Vec6d(d)) * t.Inverse()).Log();
        },
        Eigen::VectorXd::Zero(6));
    const Eigen::MatrixXd jr = NumericJacobian(
        [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
          return (t.Inverse() * SE3d::Exp(xi + Vec6d(d))).Log();
        },
        Eigen::VectorXd::Zero(6));
    EXPECT_TRUE(MatrixNear(SE3d::LeftJacobian(xi), jl, 1e-8)) << "theta " << theta;
    EXPECT_TRUE(MatrixNear(SE3d::RightJacobian(xi), jr, 1e-8)) << "theta " << theta;
  }
}

TEST(SE3, JacobianInversesMatchFiniteDifferencesOfLog) {
  RandomLie random(31);
  for (double theta : kAnglesWithZero) {
    const Vec6d xi = Tangent(random.Vector3(2.0), theta * random.UnitVector());
    const SE3d t = SE3d::Exp(xi);
    EXPECT_TRUE(MatrixNear(Mat6d(SE3d::LeftJacobian(xi) * SE3d::LeftJacobianInverse(xi)),
                           Mat6d::Identity(), 1e-13))
        << "theta " << theta;
    EXPECT_TRUE(MatrixNear(Mat6d(SE3d::RightJacobian(xi) * SE3d::RightJacobianInverse(xi)),
                           Mat6d::Identity(), 1e-13))
        << "theta " << theta;
    const Eigen::MatrixXd jl_inv = NumericJacobian(
        [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
          return (SE3d::Exp(Vec6d(d)) * t).Log();
        },
        Eigen::VectorXd::Zero(6));
    const Eigen::MatrixXd jr_inv = NumericJacobian(
        [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
          return (t * SE3d::Exp(Vec6d(d))).Log();
        },
        Eigen::VectorXd::Zero(6));
    EXPECT_TRUE(MatrixNear(SE3d::LeftJacobianInverse(xi), jl_inv, 1e-7)) << "theta " << theta;
    EXPECT_TRUE(MatrixNear(SE3d::RightJacobianInverse(xi), jr_inv, 1e-7)) << "theta " << theta;
  }
}

TEST(SE3, CastPreservesTheTransform) {
  RandomLie random(32);
  const SE3d t = random.RandomSE3();
  const SE3f f = t.cast<float>();
  EXPECT_TRUE(MatrixNear(f.matrix(), t.matrix(), 1e-6));
  const Vec6f xi = Vec6f(0.1f, -0.2f, 0.3f, 1e-6f, 2e-6f, -1e-6f);
  EXPECT_TRUE(MatrixNear(SE3f::Exp(xi).Log(), xi, 1e-6));
}

}  // namespace
}  // namespace mgso
