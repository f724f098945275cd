#include "mgso/geometry/sim3.h"

#include <cmath>
#include <utility>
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

Vec7d Tangent(const Vec3d& upsilon, const Vec3d& omega, double sigma) {
  Vec7d xi;
  xi << upsilon, omega, sigma;
  return xi;
}

// (θ, σ) pairs covering every branch of the W coefficients: θ at zero, below and above the
// θ → 0 limit, σ at zero, in the σ series, tiny against θ, and large.
const std::vector<std::pair<double, double>> kAngleLogScale = {
    {0.0, 0.0},   {0.0, 1e-9},       {0.0, 5e-3},  {0.0, 0.7},   {1e-12, 0.0},  {1e-12, -5e-3},
    {1e-12, 0.7}, {1e-9, 0.0},       {1e-9, 1e-9}, {1e-9, -0.4}, {1e-6, 1e-12}, {1e-6, 0.5},
    {1e-3, 1e-3}, {0.05, 0.0},       {0.5, 1e-12}, {0.5, -1.5},  {1.0, 0.3},    {2.0, 0.0},
    {3.0, -0.8},  {kPi - 1e-6, 0.2}, {kPi, -0.3},
};

TEST(Sim3, TangentOrderIsTranslationRotationLogScale) {
  const Sim3d s = Sim3d::Exp(Tangent(Vec3d::Zero(), Vec3d::Zero(), std::log(2.0)));
  EXPECT_NEAR(s.scale(), 2.0, 1e-15);
  EXPECT_TRUE(MatrixNear(s * Vec3d(1, 2, 3), Vec3d(2, 4, 6), 1e-15));
  const Sim3d t = Sim3d::Exp(Tangent(Vec3d(1, 2, 3), Vec3d::Zero(), 0.0));
  EXPECT_TRUE(MatrixNear(t.translation(), Vec3d(1, 2, 3), 0.0));
  EXPECT_EQ(t.scale(), 1.0);
}

TEST(Sim3, ExpMatchesMatrixExponential) {
  RandomLie random(41);
  for (const auto& [theta, sigma] : kAngleLogScale) {
    const Vec7d xi = Tangent(random.Vector3(2.0), theta * random.UnitVector(), sigma);
    const Mat4d expected = Sim3d::Hat(xi).exp();
    EXPECT_TRUE(MatrixNear(Sim3d::Exp(xi).matrix(), expected, 1e-14 * expected.norm()))
        << "theta " << theta << " sigma " << sigma;
  }
  for (int i = 0; i < 50; ++i) {
    const Vec7d xi = random.Sim3Tangent(kPi);
    const Mat4d expected = Sim3d::Hat(xi).exp();
    EXPECT_TRUE(MatrixNear(Sim3d::Exp(xi).matrix(), expected, 1e-14 * expected.norm()));
  }
}

TEST(Sim3, ReducesToSE3AtUnitScale) {
  RandomLie random(42);
  for (int i = 0; i < 20; ++i) {
    const Vec6d xi = random.SE3Tangent();
    const Sim3d s = Sim3d::Exp(Tangent(xi.head<3>(), xi.tail<3>(), 0.0));
    EXPECT_TRUE(MatrixNear(s.matrix(), SE3d::Exp(xi).matrix(), 1e-14));
  }
}

TEST(Sim3, LogInvertsExpAtRandomTangents) {
  RandomLie random(43);
  for (int i = 0; i < 200; ++i) {
    const Vec7d xi = random.Sim3Tangent(3.1);
    EXPECT_TRUE(MatrixNear(Sim3d::Exp(xi).Log(), xi, 1e-12));
    const Sim3d s = random.RandomSim3();
    EXPECT_TRUE(MatrixNear(Sim3d::Exp(s.Log()).matrix(), s.matrix(), 1e-14));
  }
}

TEST(Sim3, LogInvertsExpAtEveryBranch) {
  RandomLie random(44);
  for (const auto& [theta, sigma] : kAngleLogScale) {
    const Vec7d xi = Tangent(random.Vector3(2.0), theta * random.UnitVector(), sigma);
    const Sim3d s = Sim3d::Exp(xi);
    const Vec7d log = s.Log();
    EXPECT_TRUE(MatrixNear(Sim3d::Exp(log).matrix(), s.matrix(), 1e-14))
        << "theta " << theta << " sigma " << sigma;
    if (theta == kPi) continue;  // ω may come back negated, checked through Exp above.
    EXPECT_TRUE(MatrixNear(log.head<3>(), xi.head<3>(), 1e-11))
        << "theta " << theta << " sigma " << sigma;
    EXPECT_LE((log.segment<3>(3) - xi.segment<3>(3)).norm(), 1e-15 * std::max(theta, 1e-3))
        << "theta " << theta << " sigma " << sigma;
    EXPECT_NEAR(log[6], sigma, 1e-15 * std::max(std::abs(sigma), 1.0));
  }
}

TEST(Sim3, GroupOperationsMatchMatrices) {
  RandomLie random(45);
  for (int i = 0; i < 20; ++i) {
    const Sim3d a = random.RandomSim3();
    const Sim3d b = random.RandomSim3();
    const Vec3d p = random.Vector3();
    EXPECT_TRUE(MatrixNear((a * b).matrix(), Mat4d(a.matrix() * b.matrix()), 1e-13));
    EXPECT_TRUE(MatrixNear(a.Inverse().matrix(), Mat4d(a.matrix().inverse()), 1e-13));
    EXPECT_TRUE(MatrixNear((a * a.Inverse()).matrix(), Mat4d::Identity(), 1e-14));
    EXPECT_TRUE(MatrixNear(a * p, Vec3d((a.matrix() * p.homogeneous()).head<3>()), 1e-14));
    EXPECT_TRUE(MatrixNear(a.matrix3x4(), a.matrix().topRows<3>(), 0.0));
    EXPECT_NEAR((a * b).scale(), a.scale() * b.scale(), 1e-15);
    Sim3d c = a;
    c *= b;
    EXPECT_TRUE(MatrixNear(c.matrix(), (a * b).matrix(), 0.0));
  }
}

TEST(Sim3, FromMatrixAndConstructorsValidate) {
  RandomLie random(46);
  const Sim3d s = random.RandomSim3();
  const Sim3d t = Sim3d::FromMatrix(s.matrix());
  EXPECT_NEAR(t.scale(), s.scale(), 1e-15);
  EXPECT_TRUE(MatrixNear(t.matrix(), s.matrix(), 1e-14));
  const SE3d rigid = random.RandomSE3();
  EXPECT_TRUE(MatrixNear(Sim3d(rigid).matrix(), rigid.matrix(), 0.0));
  EXPECT_NEAR(s.log_scale(), std::log(s.scale()), 0.0);
  EXPECT_THROW(Sim3d(0.0, SO3d(), Vec3d::Zero()), std::invalid_argument);
  EXPECT_THROW(Sim3d(-1.0, SO3d(), Vec3d::Zero()), std::invalid_argument);
  EXPECT_THROW(Sim3d(std::nan(""), SO3d(), Vec3d::Zero()), std::invalid_argument);
  Sim3d u;
  EXPECT_THROW(u.set_scale(0.0), std::invalid_argument);
  Mat4d reflection = Mat4d::Identity();
  reflection(2, 2) = -1;
  EXPECT_THROW(Sim3d::FromMatrix(reflection), std::invalid_argument);
}

TEST(Sim3, HatAndVeeAreInverse) {
  RandomLie random(47);
  const Vec7d xi = random.Sim3Tangent();
  EXPECT_TRUE(MatrixNear(Sim3d::Vee(Sim3d::Hat(xi)), xi, 1e-15));
}

TEST(Sim3, AdjointConjugatesTangents) {
  RandomLie random(48);
  for (int i = 0; i < 20; ++i) {
    const Sim3d t = random.RandomSim3();
    const Sim3d u = random.RandomSim3();
    const Vec7d xi = random.Sim3Tangent(2.0);
    const Mat4d conjugated = (t * Sim3d::Exp(xi) * t.Inverse()).matrix();
    EXPECT_TRUE(
        MatrixNear(Sim3d::Exp(t.Adjoint() * xi).matrix(), conjugated, 1e-13 * conjugated.norm()));
    EXPECT_TRUE(MatrixNear(Mat4d(t.matrix() * Sim3d::Hat(xi) * t.Inverse().matrix()),
                           Sim3d::Hat(t.Adjoint() * xi), 1e-13));
    EXPECT_TRUE(MatrixNear((t * u).Adjoint(), Mat7d(t.Adjoint() * u.Adjoint()), 1e-13));
    EXPECT_TRUE(MatrixNear(t.Inverse().Adjoint(), Mat7d(t.Adjoint().inverse()), 1e-13));
  }
}

TEST(Sim3, ActionJacobianMatchesFiniteDifferences) {
  RandomLie random(49);
  for (int i = 0; i < 10; ++i) {
    const Sim3d t = random.RandomSim3();
    const Vec3d p = random.Vector3(3.0);
    const Eigen::MatrixXd numeric = NumericJacobian(
        [&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return Sim3d::Exp(Vec7d(d)) * t * p; },
        Eigen::VectorXd::Zero(7));
    EXPECT_TRUE(MatrixNear(Sim3d::ActionJacobian(t * p), numeric, 1e-8));
  }
}

TEST(Sim3, CastPreservesTheTransform) {
  RandomLie random(50);
  const Sim3d s = random.RandomSim3();
  const Sim3f f = s.cast<float>();
  EXPECT_TRUE(MatrixNear(f.matrix(), s.matrix(), 1e-5));
  const Vec7f xi = (Vec7f() << 0.1f, -0.2f, 0.3f, 1e-6f, 2e-6f, -1e-6f, 1e-7f).finished();
  EXPECT_TRUE(MatrixNear(Sim3f::Exp(xi).Log(), xi, 1e-6));
}

}  // namespace
}  // namespace mgso
