#pragma once
// Test-only helpers for the geometry tests: seeded random group elements and a matrix
// comparison whose failure message prints both matrices.

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "mgso/geometry/se3.h"
#include "mgso/geometry/sim3.h"
#include "mgso/geometry/so3.h"
#include "mgso/geometry/types.h"

namespace mgso::testing {

inline constexpr double kPi = std::numbers::pi;

// max |a - b| <= tolerance, elementwise.
template <typename A, typename B>
::testing::AssertionResult MatrixNear(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                      double tolerance) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "sizes differ: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  const double error =
      (a.template cast<double>() - b.template cast<double>()).cwiseAbs().maxCoeff();
  if (error <= tolerance) return ::testing::AssertionSuccess();
  std::ostringstream message;
  message.precision(17);
  message << "max |a - b| = " << error << " > " << tolerance << "\na =\n" << a << "\nb =\n" << b;
  return ::testing::AssertionFailure() << message.str();
}

class RandomLie {
 public:
  explicit RandomLie(unsigned seed = 42) : engine_(seed) {}

  double Uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(engine_);
  }
  Vec3d UnitVector() {
    std::normal_distribution<double> normal;
    Vec3d v(normal(engine_), normal(engine_), normal(engine_));
    return v.normalized();
  }
  Vec3d Vector3(double scale = 1.0) {
    return Vec3d(Uniform(-scale, scale), Uniform(-scale, scale), Uniform(-scale, scale));
  }
  // A rotation vector of angle uniform in [0, max_angle].
  Vec3d RotationVector(double max_angle = 3.0) { return Uniform(0.0, max_angle) * UnitVector(); }
  Vec6d SE3Tangent(double max_angle = 3.0, double translation = 2.0) {
    Vec6d xi;
    xi << Vector3(translation), RotationVector(max_angle);
    return xi;
  }
  Vec7d Sim3Tangent(double max_angle = 3.0, double translation = 2.0, double log_scale = 1.0) {
    Vec7d xi;
    xi << Vector3(translation), RotationVector(max_angle), Uniform(-log_scale, log_scale);
    return xi;
  }
  SO3d RandomSO3() { return SO3d::Exp(RotationVector(kPi)); }
  SE3d RandomSE3() { return SE3d(RandomSO3(), Vector3(2.0)); }
  Sim3d RandomSim3() { return Sim3d(std::exp(Uniform(-1.0, 1.0)), RandomSO3(), Vector3(2.0)); }

 private:
  std::mt19937 engine_;
};

}  // namespace mgso::testing
