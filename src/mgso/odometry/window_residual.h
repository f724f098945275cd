#pragma once
// One point's residual in one target keyframe (DSO's PointFrameResidual::linearize): the
// 8-pixel pattern, weighted by the gradient weights and the Huber norm, with its Jacobian
// with respect to the host's and the target's states and the point's inverse depth.
//
//   r_j = w_j (I_t(π(T_th π⁻¹(p + o_j, ρ))) − a_ht (I_h(p + o_j) − b_h) − b_t)
//
// Residuals and image gradients are taken at the current state; the geometric Jacobian of
// the centre pixel at the keyframes' linearization points (First-Estimate Jacobians) and is
// shared by the pattern, as DSO does.

#include "mgso/odometry/window.h"

namespace mgso::odometry {

// Per (host, target) pair: the current transform for evaluating residuals and the
// linearization-point transform for the Jacobians.
struct PairPrecalc {
  Mat3f KRKi;  // K R_th K⁻¹ (current)
  Vec3f Kt;    // K t_th (current)
  Mat3d R_fej;
  Vec3d t_fej;
  Mat6d minus_adjoint_fej;  // −Adj(T_th) at the linearization points
  float a_rel = 1.0f;       // current a_ht
  float b_rel = 0.0f;       // current b_ht
  double a_rel_fej = 1.0;   // a_ht at the linearization points (affine Jacobians)
  double b_host_fej = 0.0;
};

PairPrecalc MakePairPrecalc(const Keyframe& host, const Keyframe& target,
                            const PinholeCamera& camera);

// Columns: host pose (6), host a, b, target pose (6), target a, b, inverse depth.
inline constexpr int kResidualColumns = 17;
struct ResidualLinearization {
  Eigen::Matrix<double, kPatternSize, 1> r;                 // weighted residuals
  Eigen::Matrix<double, kPatternSize, kResidualColumns> J;  // weighted Jacobian
  // The IRLS weight of each pattern pixel (√Huber · gradient weight): r and J are the raw
  // residual and its Jacobian times it, the weight itself held constant (Gauss-Newton).
  Eigen::Matrix<double, kPatternSize, 1> weight;
};

// Evaluates the residual (energy and centre projection into `residual`) and, when `lin` is
// given, its linearization. Returns kOob when a pattern pixel leaves the target image,
// kOutlier above the energy threshold of host or target or with too little gradient.
ResidualState EvaluateResidual(const ActivePoint& point, const Keyframe& host,
                               const Keyframe& target, const PairPrecalc& pair,
                               const PinholeCamera& camera, PointResidual* residual,
                               ResidualLinearization* lin);

}  // namespace mgso::odometry
