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

#include "mgso/odometry/back_end/window.h"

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

// Columns of the dense Jacobian: host pose (6), host a, b, target pose (6), target a, b,
// inverse depth.
inline constexpr int kResidualColumns = 17;

// A residual's linearization in the compact form the accumulation needs (see
// window_accumulator.h): per pattern pixel the weighted residual, the IRLS weight, the
// weighted image gradient and the weighted host intensity; shared by the pattern, the
// centre pixel's warp Jacobian at the linearization points. DenseJacobian expands it.
struct ResidualLinearization {
  // The IRLS weight of each pattern pixel (√Huber · gradient weight): r and every
  // Jacobian row carry it, the weight itself held constant (Gauss-Newton).
  Eigen::Matrix<double, kPatternSize, 1> weight;
  Eigen::Matrix<double, kPatternSize, 1> r;         // s_j · r_j
  Eigen::Matrix<double, kPatternSize, 2> gradient;  // s_j · ∇I_t at the pattern pixel
  // α_j = s_j · (I_h(p_j) − b_h) with b_h at the linearization point: ∂r_j/∂a_h = a_ht·α_j.
  Eigen::Matrix<double, kPatternSize, 1> alpha;
  Eigen::Matrix<double, 2, 6> d_pixel_d_pose;  // centre pixel / relative pose (FEJ)
  Eigen::Vector2d d_pixel_d_idepth;            // centre pixel / ρ (FEJ)
};

// The full weighted 8×17 Jacobian of the residual (columns above):
//   host pose = g_j D (−Adj(T_th)),  target pose = g_j D,  depth = g_j D_ρ,
//   host a, b = a_ht α_j, a_ht s_j,  target a, b = −a_ht α_j, −s_j,
// with g_j the weighted gradient and D, D_ρ the warp Jacobians.
Eigen::Matrix<double, kPatternSize, kResidualColumns> DenseJacobian(
    const ResidualLinearization& lin, const PairPrecalc& pair);

// Evaluates the residual (energy and centre projection into `residual`) and, when `lin` is
// given, its linearization. Returns kOob when a pattern pixel leaves the target image,
// kOutlier above the energy threshold of host or target or with too little gradient.
ResidualState EvaluateResidual(const ActivePoint& point, const Keyframe& host,
                               const Keyframe& target, const PairPrecalc& pair,
                               const PinholeCamera& camera, PointResidual* residual,
                               ResidualLinearization* lin);

}  // namespace mgso::odometry
