#include "mgso/geometry/so3.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "mgso/geometry/lie_series.h"
#include "mgso/testing/lie_test_util.h"
#include "mgso/testing/numeric_diff.h"

namespace mgso {
namespace {

using testing::kPi;
using testing::MatrixNear;
using testing::NumericJacobian;
using testing::RandomLie;

// Angles that exercise every branch of the series: tiny, inside the series, on both sides of
// each threshold, generic, and near π.
const std::vector<double> kTestAngles = {1e-9,   1e-6, 1e-3,   0.05, 0.0999, 0.1001,
                                         0.9999, 1.0,  1.0001, 2.0,  2.5,    3.0};

TEST(SO3, CoefficientsMatchHighPrecisionValues) {
  // Reference values from mpmath at 120 digits for the closed forms.
  struct Row {
    double theta, a, b, c, d, q2, q3;
  };
  const Row rows[] = {
      {1e-08, 0.99999999999999998333, 0.49999999999999999583, 0.16666666666666666583,
       0.083333333333333333472, 0.041666666666666666528, 0.0083333333333333332937},
      {0.001, 0.99999983333334166667, 0.49999995833333472222, 0.16666665833333353175,
       0.083333334722222255291, 0.041666665277777802579, 0.0083333329365079447751},
      {0.05, 0.99958338541356657585, 0.49989584201350137484, 0.16664583457336964108,
       0.083336805762248368045, 0.041663194599450059329, 0.0083323413215096776607},
      {0.0999999, 0.99833416979828105157, 0.49958347303020090115, 0.16658335333843492809,
       0.083347225502136461154, 0.041652780285428800541, 0.0083293659139176533761},
      {0.1000001, 0.99833416313827867132, 0.49958347136464504809, 0.16658335300526029186,
       0.083347225557718481658, 0.041652780229893082951, 0.0083293658980512500579},
      {0.2999999, 0.98506736544808576723, 0.49626123442274659655, 0.1659182723000990332,
       0.083458601710835942167, 0.041541867441833720943, 0.0082976859626258486015},
      {0.3000001, 0.98506734562750815853, 0.49626122945267437133, 0.1659182713043767205,
       0.083458601878219312593, 0.041541867275701965716, 0.0082976859151850804826},
      {0.9999999, 0.84147101492476318911, 0.4596977019243002871, 0.15852901678103856512,
       0.084756138852255487399, 0.040302306136160532864, 0.007944675798342783516},
      {1.0000001, 0.84147095469102739942, 0.45969768633941959549, 0.15852901360316827614,
       0.084756139435292625663, 0.040302305600118876757, 0.0079446756461074068689},
      {1, 0.84147098480789650665, 0.4596976941318602826, 0.15852901519210349335,
       0.084756139143774040366, 0.040302305868139717401, 0.0079446757222250987217},
      {2.5, 0.23938885764158259762, 0.28818297848750939437, 0.12169778277734678438,
       0.093545316549094286453, 0.0338907234419984969, 0.0061528295875624767015},
      {3.141592653589793, 3.8981718325193755985e-17, 0.20264236728467555869, 0.10132118364233777539,
       0.1013211836423377696, 0.030128627311800216092, 0.0051329911273421677947},
  };
  for (const Row& row : rows) {
    SCOPED_TRACE(row.theta);
    // Series branches are exact to rounding; closed forms above a threshold lose up to
    // eps/θ² to cancellation.
    const auto near = [](double got, double want, double relative) {
      return std::abs(got - want) <= relative * std::abs(want) + 1e-16;
    };
    EXPECT_TRUE(near(internal::SinOverTheta(row.theta), row.a, 1e-15));
    EXPECT_TRUE(near(internal::OneMinusCosOverTheta2(row.theta), row.b, 1e-15));
    EXPECT_TRUE(near(internal::ThetaMinusSinOverTheta3(row.theta), row.c, 5e-13));
    EXPECT_TRUE(near(internal::InverseJacobianCoefficient(row.theta), row.d, 5e-13));
    EXPECT_TRUE(near(internal::SE3QCoefficient2(row.theta), row.q2, 5e-13));
    EXPECT_TRUE(near(internal::SE3QCoefficient3(row.theta), row.q3, 5e-13));
    if (row.theta < 0.1) {
      EXPECT_TRUE(near(internal::ThetaMinusSinOverTheta3(row.theta), row.c, 1e-15));
      EXPECT_TRUE(near(internal::InverseJacobianCoefficient(row.theta), row.d, 1e-15));
      EXPECT_TRUE(near(internal::SE3QCoefficient2(row.theta), row.q2, 1e-15));
    }
    if (row.theta < 1.0) {
      EXPECT_TRUE(near(internal::SE3QCoefficient3(row.theta), row.q3, 1e-15));
    }
  }
}

TEST(SO3, HatIsCrossProductAndVeeInvertsIt) {
  RandomLie random(1);
  for (int i = 0; i < 20; ++i) {
    const Vec3d v = random.Vector3();
    const Vec3d w = random.Vector3();
    EXPECT_TRUE(MatrixNear(Hat(v) * w, v.cross(w), 1e-15));
    EXPECT_TRUE(MatrixNear(Vee(Hat(v)), v, 0.0));
    EXPECT_TRUE(MatrixNear(Mat3d(Hat(v).transpose()), Mat3d(-Hat(v)), 0.0));
  }
}

TEST(SO3, ExpMatchesMatrixExponential) {
  RandomLie random(2);
  for (double theta : kTestAngles) {
    const Vec3d omega = theta * random.UnitVector();
    const Mat3d expected = Hat(omega).exp();
    EXPECT_TRUE(MatrixNear(SO3d::Exp(omega).matrix(), expected, 1e-14)) << "theta " << theta;
  }
  for (int i = 0; i < 50; ++i) {
    const Vec3d omega = random.RotationVector(kPi);
    EXPECT_TRUE(MatrixNear(SO3d::Exp(omega).matrix(), Mat3d(Hat(omega).exp()), 1e-14));
  }
}

TEST(SO3, LogInvertsExpAtRandomTangents) {
  RandomLie random(3);
  for (int i = 0; i < 200; ++i) {
    const Vec3d omega = random.RotationVector(3.1);
    EXPECT_TRUE(MatrixNear(SO3d::Exp(omega).Log(), omega, 1e-13));
    const SO3d r = random.RandomSO3();
    EXPECT_TRUE(MatrixNear(SO3d::Exp(r.Log()).matrix(), r.matrix(), 1e-14));
  }
}

TEST(SO3, LogInvertsExpAtTinyAngles) {
  RandomLie random(4);
  for (double theta : {0.0, 1e-300, 1e-15, 1e-12, 1e-9, 1e-6, 1e-4}) {
    const Vec3d omega = theta * random.UnitVector();
    const SO3d r = SO3d::Exp(omega);
    // Relative accuracy: an absolute 1e-15 would pass a Log that returns zero.
    EXPECT_LE((r.Log() - omega).norm(), 1e-15 * theta) << "theta " << theta;
    const Mat3d first_order = Mat3d::Identity() + Hat(omega);
    EXPECT_TRUE(MatrixNear(r.matrix(), first_order, theta * theta + 1e-16)) << "theta " << theta;
  }
  EXPECT_TRUE(MatrixNear(SO3d::Exp(Vec3d::Zero()).matrix(), Mat3d::Identity(), 0.0));
  EXPECT_TRUE(MatrixNear(SO3d().Log(), Vec3d::Zero(), 0.0));
}

TEST(SO3, LogInvertsExpNearPi) {
  RandomLie random(5);
  for (int i = 0; i < 20; ++i) {
    const Vec3d axis = random.UnitVector();
    for (double theta : {kPi - 1e-3, kPi - 1e-6, kPi - 1e-9, kPi}) {
      const Vec3d omega = theta * axis;
      const SO3d r = SO3d::Exp(omega);
      const Vec3d log = r.Log();
      EXPECT_LE(log.norm(), kPi + 1e-15);
      // At exactly π, ω and -ω are the same rotation; either is a correct logarithm.
      const double error = std::min((log - omega).norm(), (log + omega).norm());
      EXPECT_LE(error, 1e-13) << "theta " << theta;
      if (theta < kPi) {
        EXPECT_LE((log - omega).norm(), 1e-14) << "theta " << theta;
      }
      EXPECT_TRUE(MatrixNear(SO3d::Exp(log).matrix(), r.matrix(), 1e-14));
    }
  }
}

TEST(SO3, LogOfHalfTurnMatricesHasTheRightAxis) {
  RandomLie random(6);
  for (int i = 0; i < 20; ++i) {
    const Vec3d axis = random.UnitVector();
    // A half turn about a: R = 2 a aᵀ - I.
    const Mat3d r = 2.0 * axis * axis.transpose() - Mat3d::Identity();
    const Vec3d log = SO3d::FromMatrix(r).Log();
    EXPECT_NEAR(log.norm(), kPi, 1e-14);
    EXPECT_NEAR(std::abs(log.normalized().dot(axis)), 1.0, 1e-14);
    EXPECT_TRUE(MatrixNear(SO3d::Exp(log).matrix(), r, 1e-14));
  }
  const Vec3d log_x = SO3d::FromMatrix(Vec3d(1, -1, -1).asDiagonal()).Log();
  EXPECT_TRUE(MatrixNear(log_x.cwiseAbs(), Vec3d(kPi, 0, 0), 1e-15));
}

TEST(SO3, LogOfAngleAboveHalfTurnWrapsIntoZeroToPi) {
  const Vec3d axis = Vec3d(1, 2, 3).normalized();
  const Vec3d log = SO3d::Exp(4.0 * axis).Log();
  EXPECT_TRUE(MatrixNear(log, Vec3d(-(2.0 * kPi - 4.0) * axis), 1e-14));
}

TEST(SO3, FromMatrixProjectsToNearestRotation) {
  RandomLie random(7);
  for (int i = 0; i < 20; ++i) {
    const SO3d r = random.RandomSO3();
    EXPECT_TRUE(MatrixNear(SO3d::FromMatrix(r.matrix()).matrix(), r.matrix(), 1e-15));
    // A small symmetric perturbation is removed by the projection; R (I + εS) projects to R.
    Mat3d s = Mat3d::Random();
    s = 0.5 * (s + s.transpose()).eval();
    const Mat3d perturbed = r.matrix() * (Mat3d::Identity() + 1e-3 * s);
    const Mat3d projected = SO3d::FromMatrix(perturbed).matrix();
    EXPECT_TRUE(MatrixNear(projected, r.matrix(), 1e-14));
    EXPECT_TRUE(MatrixNear(Mat3d(projected * projected.transpose()), Mat3d::Identity(), 4e-15));
    EXPECT_NEAR(projected.determinant(), 1.0, 4e-15);
  }
  // A reflection maps to a proper rotation.
  EXPECT_NEAR(SO3d::FromMatrix(Vec3d(1, 1, -1).asDiagonal()).matrix().determinant(), 1.0, 1e-15);
}

TEST(SO3, FromQuaternionNormalizes) {
  const SO3d r = SO3d::FromQuaternion(Quatd(2.0, 0.0, 0.0, 2.0));
  EXPECT_NEAR(r.unit_quaternion().norm(), 1.0, 4e-16);
  EXPECT_TRUE(MatrixNear(r * Vec3d(1, 0, 0), Vec3d(0, 1, 0), 1e-15));
  EXPECT_THROW(SO3d::FromQuaternion(Quatd(0, 0, 0, 0)), std::invalid_argument);
  EXPECT_THROW(SO3d::FromQuaternion(Quatd(std::nan(""), 0, 0, 1)), std::invalid_argument);
}

TEST(SO3, GroupOperationsMatchMatrices) {
  RandomLie random(8);
  for (int i = 0; i < 20; ++i) {
    const SO3d a = random.RandomSO3();
    const SO3d b = random.RandomSO3();
    const Vec3d p = random.Vector3();
    EXPECT_TRUE(MatrixNear((a * b).matrix(), Mat3d(a.matrix() * b.matrix()), 1e-15));
    EXPECT_TRUE(MatrixNear(a.Inverse().matrix(), Mat3d(a.matrix().transpose()), 1e-15));
    EXPECT_TRUE(MatrixNear((a * a.Inverse()).matrix(), Mat3d::Identity(), 1e-15));
    EXPECT_TRUE(MatrixNear(a * p, Vec3d(a.matrix() * p), 1e-15));
    SO3d c = a;
    c *= b;
    EXPECT_TRUE(MatrixNear(c.matrix(), (a * b).matrix(), 0.0));
  }
}

TEST(SO3, ChainedProductsStayUnit) {
  RandomLie random(9);
  SO3d r;
  for (int i = 0; i < 10000; ++i) r *= random.RandomSO3();
  EXPECT_NEAR(r.unit_quaternion().norm(), 1.0, 1e-15);
}

TEST(SO3, AdjointConjugatesTangents) {
  RandomLie random(10);
  for (int i = 0; i < 20; ++i) {
    const SO3d r = random.RandomSO3();
    const SO3d s = random.RandomSO3();
    const Vec3d omega = random.RotationVector(2.0);
    EXPECT_TRUE(MatrixNear(SO3d::Exp(r.Adjoint() * omega).matrix(),
                           (r * SO3d::Exp(omega) * r.Inverse()).matrix(), 1e-14));
    EXPECT_TRUE(MatrixNear((r * s).Adjoint(), Mat3d(r.Adjoint() * s.Adjoint()), 1e-15));
  }
}

TEST(SO3, LeftAndRightJacobiansMatchFiniteDifferences) {
  RandomLie random(11);
  for (double theta : kTestAngles) {
    const Vec3d phi = theta * random.UnitVector();
    const SO3d r = SO3d::Exp(phi);
    // Exp(φ + δ) ≈ Exp(Jl δ) Exp(φ) ≈ Exp(φ) Exp(Jr δ).
    const Eigen::MatrixXd jl = NumericJacobian(
        [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
          return (SO3d::Exp(phi + Vec3d(d)) * r.Inverse()).Log();
        },
        Eigen::VectorXd::Zero(3));
    const Eigen::MatrixXd jr = NumericJacobian(
        [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
          return (r.Inverse() * SO3d::Exp(phi + Vec3d(d))).Log();
        },
        Eigen::VectorXd::Zero(3));
    EXPECT_TRUE(MatrixNear(SO3d::LeftJacobian(phi), jl, 1e-8)) << "theta " << theta;
    EXPECT_TRUE(MatrixNear(SO3d::RightJacobian(phi), jr, 1e-8)) << "theta " << theta;
    EXPECT_TRUE(
        MatrixNear(SO3d::RightJacobian(phi), Mat3d(SO3d::LeftJacobian(phi).transpose()), 1e-15));
  }
}

TEST(SO3, JacobianInversesMatchFiniteDifferencesOfLog) {
  RandomLie random(12);
  for (double theta : kTestAngles) {
    const Vec3d phi = theta * random.UnitVector();
    const SO3d r = SO3d::Exp(phi);
    EXPECT_TRUE(MatrixNear(Mat3d(SO3d::LeftJacobian(phi) * SO3d::LeftJacobianInverse(phi)),
                           Mat3d::Identity(), 1e-14))
        << "theta " << theta;
    EXPECT_TRUE(MatrixNear(Mat3d(SO3d::RightJacobian(phi) * SO3d::RightJacobianInverse(phi)),
                           Mat3d::Identity(), 1e-14))
        << "theta " << theta;
    // Log(Exp(δ) R) ≈ φ + Jl⁻¹ δ and Log(R Exp(δ)) ≈ φ + Jr⁻¹ δ.
    const Eigen::MatrixXd jl_inv = NumericJacobian(
        [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
          return (SO3d::Exp(Vec3d(d)) * r).Log();
        },
        Eigen::VectorXd::Zero(3));
    const Eigen::MatrixXd jr_inv = NumericJacobian(
        [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
          return (r * SO3d::Exp(Vec3d(d))).Log();
        },
        Eigen::VectorXd::Zero(3));
    EXPECT_TRUE(MatrixNear(SO3d::LeftJacobianInverse(phi), jl_inv, 1e-7)) << "theta " << theta;
    EXPECT_TRUE(MatrixNear(SO3d::RightJacobianInverse(phi), jr_inv, 1e-7)) << "theta " << theta;
  }
}

TEST(SO3, JacobianInverseIsFiniteAtPi) {
  const Vec3d phi = kPi * Vec3d(0, 0, 1);
  const Mat3d product = SO3d::LeftJacobian(phi) * SO3d::LeftJacobianInverse(phi);
  EXPECT_TRUE(MatrixNear(product, Mat3d::Identity(), 1e-14));
}

TEST(SO3, PointActionJacobianMatchesFiniteDifferences) {
  RandomLie random(13);
  const SO3d r = random.RandomSO3();
  const Vec3d p = random.Vector3();
  const Eigen::MatrixXd numeric = NumericJacobian(
      [&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return SO3d::Exp(Vec3d(d)) * r * p; },
      Eigen::VectorXd::Zero(3));
  EXPECT_TRUE(MatrixNear(Mat3d(-Hat(r * p)), numeric, 1e-9));
}

TEST(SO3, CastPreservesTheRotation) {
  RandomLie random(14);
  const SO3d r = random.RandomSO3();
  const SO3f f = r.cast<float>();
  EXPECT_NEAR(f.unit_quaternion().norm(), 1.0f, 1e-6f);
  EXPECT_TRUE(MatrixNear(f.matrix(), r.matrix(), 1e-6));
  EXPECT_TRUE(MatrixNear(f.cast<double>().matrix(), r.matrix(), 1e-6));
  // Float Exp/Log round trip, including the tiny-angle branches.
  for (float theta : {1e-7f, 1e-3f, 0.5f, 3.0f}) {
    const Vec3f omega = theta * Vec3f(0.6f, 0.0f, 0.8f);
    EXPECT_LE((SO3f::Exp(omega).Log() - omega).norm(), 1e-6f * theta + 1e-12f);
  }
}

}  // namespace
}  // namespace mgso
