#pragma once
// Central finite differences for checking analytic Jacobians and gradients.
//
//   Eigen::MatrixXd J = mgso::testing::NumericJacobian(
//       [&](const Eigen::VectorXd& x) { return f(x); }, x0);
//
// The step h is relative to max(1, |x_i|); 1e-6 gives ~1e-9 accuracy in double
// for smooth functions.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace mgso::testing {

template <typename F>
Eigen::MatrixXd NumericJacobian(F&& f, const Eigen::VectorXd& x0, double h = 1e-6) {
  const Eigen::VectorXd y0 = f(x0);
  Eigen::MatrixXd jacobian(y0.size(), x0.size());
  for (Eigen::Index i = 0; i < x0.size(); ++i) {
    const double step = h * std::max(1.0, std::abs(x0[i]));
    Eigen::VectorXd xp = x0;
    Eigen::VectorXd xm = x0;
    xp[i] += step;
    xm[i] -= step;
    jacobian.col(i) = (f(xp) - f(xm)) / (2.0 * step);
  }
  return jacobian;
}

// Gradient of a scalar function (as a column vector).
template <typename F>
Eigen::VectorXd NumericGradient(F&& f, const Eigen::VectorXd& x0, double h = 1e-6) {
  Eigen::VectorXd gradient(x0.size());
  for (Eigen::Index i = 0; i < x0.size(); ++i) {
    const double step = h * std::max(1.0, std::abs(x0[i]));
    Eigen::VectorXd xp = x0;
    Eigen::VectorXd xm = x0;
    xp[i] += step;
    xm[i] -= step;
    gradient[i] = (f(xp) - f(xm)) / (2.0 * step);
  }
  return gradient;
}

}  // namespace mgso::testing
