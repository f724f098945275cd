#include "mgso/splat/covariance.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "mgso/testing/numeric_diff.h"

namespace mgso::splat {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// A raw (unnormalized) quaternion well away from zero, and a log-scale.
Vec4d RawQuaternion(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Vec4d q(normal(rng), normal(rng), normal(rng), normal(rng));
  return 1.7 * q.normalized() + Vec4d::Constant(0.05);
}

Vec3d LogScale(std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(-1.5, 0.5);
  return {uniform(rng), uniform(rng), uniform(rng)};
}

Mat3d RandomMatrix(std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Mat3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = uniform(rng);
  return m;
}

// ⟨V, A⟩ = Σ_ij V_ij A_ij.
double Inner(const Mat3d& v, const Mat3d& a) { return v.cwiseProduct(a).sum(); }

void ExpectNear(const VectorXd& analytic, const VectorXd& numeric, double tolerance) {
  ASSERT_EQ(analytic.size(), numeric.size());
  const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < analytic.size(); ++i) {
    EXPECT_NEAR(analytic[i], numeric[i], tolerance * scale) << "entry " << i;
  }
}

TEST(Covariance, RotationMatchesEigenQuaternion) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec4d q = NormalizeQuaternion(RawQuaternion(rng));
    const Eigen::Quaterniond eigen_q(q[0], q[1], q[2], q[3]);  // (w, x, y, z) constructor
    EXPECT_LT((QuaternionToRotation(q) - eigen_q.toRotationMatrix()).norm(), 1e-12);
  }
}

TEST(Covariance, IsRotatedSquaredScale) {
  std::mt19937 rng(2);
  const Vec4d q_raw = RawQuaternion(rng);
  const Vec3d log_scale = LogScale(rng);
  const Mat3d r = QuaternionToRotation(NormalizeQuaternion(q_raw));
  const Vec3d s = log_scale.array().exp();
  const Mat3d expected = r * s.cwiseAbs2().asDiagonal() * r.transpose();
  const Mat3d covariance = QuatScaleToCovariance(q_raw, log_scale);
  EXPECT_LT((covariance - expected).norm(), 1e-12);
  EXPECT_LT((covariance - covariance.transpose()).norm(), 1e-15);
  // The raw quaternion's length does not matter.
  EXPECT_LT((QuatScaleToCovariance(Vec4d(3.0 * q_raw), log_scale) - covariance).norm(), 1e-12);
  // Eigenvalues are the squared scales.
  Eigen::SelfAdjointEigenSolver<Mat3d> eigen(covariance);
  Vec3d sorted = s.cwiseAbs2();
  std::sort(sorted.data(), sorted.data() + 3);
  EXPECT_LT((eigen.eigenvalues() - sorted).norm(), 1e-12);
}

TEST(Covariance, ZeroQuaternionGivesAxisAlignedFiniteResults) {
  const Vec3d log_scale(0.1, -0.2, 0.3);
  const Mat3d covariance = QuatScaleToCovariance(Vec4d::Zero().eval(), log_scale);
  const Vec3d s2 = (2.0 * log_scale).array().exp();
  EXPECT_LT((covariance - Mat3d(s2.asDiagonal())).norm(), 1e-12);
  Vec4d v_q;
  Vec3d v_log_scale;
  QuatScaleToCovarianceVjp(Vec4d::Zero().eval(), log_scale, Mat3d::Identity().eval(), &v_q,
                           &v_log_scale);
  EXPECT_TRUE(v_q.allFinite());
  EXPECT_EQ(v_q, Vec4d::Zero());
  EXPECT_TRUE(v_log_scale.allFinite());
}

TEST(Covariance, QuaternionToRotationVjpMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    // The polynomial R(q) is differentiated as is (any q, not only unit ones).
    const Vec4d q = RawQuaternion(rng);
    const Mat3d v_r = RandomMatrix(rng);
    const auto loss = [&](const VectorXd& x) {
      return Inner(v_r, QuaternionToRotation<double>(x));
    };
    ExpectNear(QuaternionToRotationVjp(q, v_r), testing::NumericGradient(loss, q), 1e-8);
  }
}

TEST(Covariance, NormalizeQuaternionVjpMatchesFiniteDifferences) {
  std::mt19937 rng(4);
  const Vec4d q = RawQuaternion(rng);
  const Vec4d v_unit(0.3, -1.1, 0.7, 0.2);
  const auto loss = [&](const VectorXd& x) { return v_unit.dot(NormalizeQuaternion<double>(x)); };
  const Vec4d v_q = NormalizeQuaternionVjp(q, v_unit);
  ExpectNear(v_q, testing::NumericGradient(loss, q), 1e-8);
  // Scaling q changes nothing, so the gradient is orthogonal to q.
  EXPECT_NEAR(v_q.dot(q), 0.0, 1e-12);
}

// The packed parameters (q_raw, ŝ) as one vector for the finite differences.
VectorXd Pack(const Vec4d& q, const Vec3d& log_scale) {
  VectorXd x(7);
  x << q, log_scale;
  return x;
}

TEST(Covariance, VjpMatchesFiniteDifferences) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec4d q_raw = RawQuaternion(rng);
    const Vec3d log_scale = LogScale(rng);
    // A non-symmetric V: the VJP must symmetrize it, as the finite differences do.
    const Mat3d v_covariance = RandomMatrix(rng);
    const auto loss = [&](const VectorXd& x) {
      return Inner(v_covariance, QuatScaleToCovariance<double>(x.head<4>(), x.tail<3>()));
    };
    Vec4d v_q;
    Vec3d v_log_scale;
    QuatScaleToCovarianceVjp(q_raw, log_scale, v_covariance, &v_q, &v_log_scale);
    ExpectNear(Pack(v_q, v_log_scale), testing::NumericGradient(loss, Pack(q_raw, log_scale)),
               1e-7);
  }
}

TEST(Covariance, FloatVjpAgreesWithDouble) {
  std::mt19937 rng(6);
  const Vec4d q_raw = RawQuaternion(rng);
  const Vec3d log_scale = LogScale(rng);
  const Mat3d v_covariance = RandomMatrix(rng);
  Vec4d v_q;
  Vec3d v_log_scale;
  QuatScaleToCovarianceVjp(q_raw, log_scale, v_covariance, &v_q, &v_log_scale);
  Vec4f v_qf;
  Vec3f v_log_scalef;
  QuatScaleToCovarianceVjp(Vec4f(q_raw.cast<float>()), Vec3f(log_scale.cast<float>()),
                           Mat3f(v_covariance.cast<float>()), &v_qf, &v_log_scalef);
  EXPECT_LT((v_qf.cast<double>() - v_q).norm(), 1e-5 * std::max(1.0, v_q.norm()));
  EXPECT_LT((v_log_scalef.cast<double>() - v_log_scale).norm(),
            1e-5 * std::max(1.0, v_log_scale.norm()));
}

TEST(Covariance, ComputeCovariancesPacksEveryRow) {
  Gaussians g = Gaussians::Zeros(3, 0);
  std::mt19937 rng(7);
  for (int i = 0; i < 3; ++i) {
    const Vec4d q = RawQuaternion(rng);
    const Vec3d s = LogScale(rng);
    for (int k = 0; k < 4; ++k) g.rotation[4 * i + k] = static_cast<float>(q[k]);
    for (int k = 0; k < 3; ++k) g.log_scale[3 * i + k] = static_cast<float>(s[k]);
  }
  std::vector<float> packed(18);
  ComputeCovariances(g, packed);
  for (int i = 0; i < 3; ++i) {
    const Mat3f c = QuatScaleToCovariance(Vec4f(Eigen::Map<const Vec4f>(&g.rotation[4 * i])),
                                          Vec3f(Eigen::Map<const Vec3f>(&g.log_scale[3 * i])));
    EXPECT_EQ(packed[6 * i + 0], c(0, 0));
    EXPECT_EQ(packed[6 * i + 1], c(0, 1));
    EXPECT_EQ(packed[6 * i + 2], c(0, 2));
    EXPECT_EQ(packed[6 * i + 3], c(1, 1));
    EXPECT_EQ(packed[6 * i + 4], c(1, 2));
    EXPECT_EQ(packed[6 * i + 5], c(2, 2));
  }
}

}  // namespace
}  // namespace mgso::splat
