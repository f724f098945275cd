#pragma once
// A Gaussian's 3D covariance from its optimized parameters, and the VJP back to them
// (reference/gaussian_splatting.md §1 "3D covariance", §2 "Scale", "Quaternion").
//
//   q̄ = q / ‖q‖            raw quaternion (w, x, y, z), normalized here
//   R = R(q̄),  S = diag(exp ŝ)
//   M = R S,   Σ = M Mᵀ
//
// Templated on the scalar: float in the projection's hot loop, double in the tests that
// compare the VJPs with finite differences. Quaternions are Vec4 in (w, x, y, z) order (not
// Eigen::Quaternion's storage order).
//
// Gradient convention: a matrix gradient v_A holds ∂L/∂A_ij with the nine entries treated
// as independent, so a symmetric Σ's off-diagonal derivative is split over its two entries.
// The VJPs symmetrize what they receive, so any split of the off-diagonal part is accepted.

#include <array>
#include <cmath>
#include <span>

#include "mgso/geometry/types.h"
#include "mgso/splat/gaussians.h"

namespace mgso::splat {

// q / ‖q‖; the zero quaternion maps to zero (whose rotation matrix below is the identity),
// so a degenerate row gives an axis-aligned Gaussian instead of NaN.
template <typename T>
Vec4<T> NormalizeQuaternion(const Vec4<T>& q) {
  const T norm = q.norm();
  return norm > T(0) ? Vec4<T>(q / norm) : Vec4<T>::Zero();
}

// q̄ = q/n: dq̄ = (I − q̄ q̄ᵀ) dq / n, a symmetric map, so v_q = (v_q̄ − (v_q̄·q̄) q̄) / n.
template <typename T>
Vec4<T> NormalizeQuaternionVjp(const Vec4<T>& q, const Vec4<T>& v_unit) {
  const T norm = q.norm();
  if (!(norm > T(0))) return Vec4<T>::Zero();
  const Vec4<T> unit = q / norm;
  return (v_unit - v_unit.dot(unit) * unit) / norm;
}

// R(q̄) for a unit quaternion (w, x, y, z).
template <typename T>
Mat3<T> QuaternionToRotation(const Vec4<T>& q) {
  const T w = q[0], x = q[1], y = q[2], z = q[3];
  const T xx = x * x, yy = y * y, zz = z * z;
  const T xy = x * y, xz = x * z, yz = y * z, wx = w * x, wy = w * y, wz = w * z;
  Mat3<T> r;  // (element-wise: Eigen's comma initializer is slow in a hot loop)
  r(0, 0) = T(1) - T(2) * (yy + zz);
  r(0, 1) = T(2) * (xy - wz);
  r(0, 2) = T(2) * (xz + wy);
  r(1, 0) = T(2) * (xy + wz);
  r(1, 1) = T(1) - T(2) * (xx + zz);
  r(1, 2) = T(2) * (yz - wx);
  r(2, 0) = T(2) * (xz - wy);
  r(2, 1) = T(2) * (yz + wx);
  r(2, 2) = T(1) - T(2) * (xx + yy);
  return r;
}

// ∂L/∂q̄_k = Σ_ij v_R_ij ∂R_ij/∂q̄_k, with the partials read off QuaternionToRotation, e.g.
// ∂R/∂w has ±2z, ±2y, ±2x on the off-diagonal entries and nothing on the diagonal, and
// ∂R/∂x has −4x on R_11 and R_22 (0-based), 2y on R_01 and R_10, 2z on R_02 and R_20,
// ∓2w on R_12 and R_21. The quaternion is the one the matrix was made from (not renormalized).
template <typename T>
Vec4<T> QuaternionToRotationVjp(const Vec4<T>& q, const Mat3<T>& v_r) {
  const T w = q[0], x = q[1], y = q[2], z = q[3];
  const Mat3<T>& g = v_r;
  Vec4<T> v_q;
  v_q[0] = T(2) * (x * (g(2, 1) - g(1, 2)) + y * (g(0, 2) - g(2, 0)) + z * (g(1, 0) - g(0, 1)));
  v_q[1] = T(2) * (-T(2) * x * (g(1, 1) + g(2, 2)) + y * (g(0, 1) + g(1, 0)) +
                   z * (g(0, 2) + g(2, 0)) + w * (g(2, 1) - g(1, 2)));
  v_q[2] = T(2) * (x * (g(0, 1) + g(1, 0)) - T(2) * y * (g(0, 0) + g(2, 2)) +
                   z * (g(1, 2) + g(2, 1)) + w * (g(0, 2) - g(2, 0)));
  v_q[3] = T(2) * (x * (g(0, 2) + g(2, 0)) + y * (g(1, 2) + g(2, 1)) -
                   T(2) * z * (g(0, 0) + g(1, 1)) + w * (g(1, 0) - g(0, 1)));
  return v_q;
}

// Σ = R S Sᵀ Rᵀ from the raw quaternion and the log-scale.
template <typename T>
Mat3<T> QuatScaleToCovariance(const Vec4<T>& q_raw, const Vec3<T>& log_scale) {
  const Vec3<T> scale = log_scale.array().exp();
  const Mat3<T> m = QuaternionToRotation(NormalizeQuaternion(q_raw)) * scale.asDiagonal();
  return m * m.transpose();
}

// VJP of QuatScaleToCovariance. With Σ = M Mᵀ:
//   dL = ⟨V, dM Mᵀ + M dMᵀ⟩ = ⟨(V + Vᵀ) M, dM⟩          → v_M = (V + Vᵀ) M
//   M = R S: dM = dR S + R dS                             → v_R = v_M S,
//                                                           v_s_j = Σ_i R_ij (v_M)_ij
//   s = exp ŝ                                             → v_ŝ = s ⊙ v_s
// then through R(q̄) and the normalization. Writes (does not add) v_q_raw and v_log_scale.
template <typename T>
void QuatScaleToCovarianceVjp(const Vec4<T>& q_raw, const Vec3<T>& log_scale,
                              const Mat3<T>& v_covariance, Vec4<T>* v_q_raw, Vec3<T>* v_log_scale) {
  const Vec4<T> q = NormalizeQuaternion(q_raw);
  const Vec3<T> scale = log_scale.array().exp();
  const Mat3<T> r = QuaternionToRotation(q);
  const Mat3<T> m = r * scale.asDiagonal();
  const Mat3<T> v_m = (v_covariance + v_covariance.transpose()) * m;
  const Mat3<T> v_r = v_m * scale.asDiagonal();
  const Vec3<T> v_scale = r.cwiseProduct(v_m).colwise().sum().transpose();
  *v_log_scale = scale.cwiseProduct(v_scale);
  *v_q_raw = NormalizeQuaternionVjp(q_raw, QuaternionToRotationVjp(q, v_r));
}

// The six unique values of a symmetric 3×3, upper triangle row by row:
// (xx, xy, xz, yy, yz, zz).
template <typename T>
std::array<T, 6> PackSymmetric3(const Mat3<T>& a) {
  return {a(0, 0), a(0, 1), a(0, 2), a(1, 1), a(1, 2), a(2, 2)};
}

// The map's covariances, one packed row (PackSymmetric3) per Gaussian.
void ComputeCovariances(const Gaussians& gaussians, std::span<float> covariances);  // [N, 6]

}  // namespace mgso::splat
