#pragma once
// View-dependent colour from spherical harmonics (reference/gaussian_splatting.md §1
// "Colour", §2 "Colour"), the real SH basis and constants of 3DGS up to degree 3:
//
//   dir = (μ − camera centre) / ‖μ − camera centre‖
//   rgb = max(0, 0.5 + C0·f_dc + Σ_{k=1..K} Y_k(dir)·c_k)        per channel, K = (d+1)²−1
//
// with c_k the rows of sh_rest (coefficient-major, see gaussians.h). Degree 0 needs no
// direction: callers may pass any dir. The VJPs recompute the clamp mask from the inputs,
// so the gradient is zero exactly for the channels the forward clamped.
//
// Templated on the scalar (float in the projection, double in the tests).

#include <array>
#include <cmath>
#include <span>
#include <type_traits>

#include "mgso/geometry/types.h"
#include "mgso/splat/gaussians.h"

namespace mgso::splat {

inline constexpr int kMaxShDegree = 3;
inline constexpr int kMaxShBasis = (kMaxShDegree + 1) * (kMaxShDegree + 1);  // 16

// Real SH constants (3DGS's SH_C1, SH_C2, SH_C3).
inline constexpr double kShC1 = 0.4886025119029199;
inline constexpr std::array<double, 5> kShC2 = {1.0925484305920792, -1.0925484305920792,
                                                0.31539156525252005, -1.0925484305920792,
                                                0.5462742152960396};
inline constexpr std::array<double, 7> kShC3 = {
    -0.5900435899266435, 2.890611442640554, -0.4570457994644658, 0.3731763325901154,
    -0.4570457994644658, 1.445305721320277, -0.5900435899266435};

// The unit view direction from the camera centre to the Gaussian (zero if they coincide).
template <typename T>
Vec3<T> ViewDirection(const Vec3<T>& position, const Vec3<T>& camera_centre) {
  const Vec3<T> d = position - camera_centre;
  const T norm = d.norm();
  return norm > T(0) ? Vec3<T>(d / norm) : Vec3<T>::Zero();
}

// dir = d/‖d‖ with d = μ − centre: v_μ = (v_dir − (v_dir·dir) dir) / ‖d‖.
template <typename T>
Vec3<T> ViewDirectionVjp(const Vec3<T>& position, const Vec3<T>& camera_centre,
                         const Vec3<T>& v_dir) {
  const Vec3<T> d = position - camera_centre;
  const T norm = d.norm();
  if (!(norm > T(0))) return Vec3<T>::Zero();
  const Vec3<T> dir = d / norm;
  return (v_dir - v_dir.dot(dir) * dir) / norm;
}

// The scalar of T: T itself, or the coefficient type of an Eigen array whose elements are
// independent lanes (the projection evaluates 16 Gaussians at once that way).
template <typename T>
struct LaneScalar {
  using type = T;
};
template <typename S, int L>
struct LaneScalar<Eigen::Array<S, L, 1>> {
  using type = S;
};

template <typename T>
T LaneConstant(typename LaneScalar<T>::type value) {
  if constexpr (std::is_arithmetic_v<T>) {
    return value;
  } else {
    return T::Constant(value);
  }
}

// Y_0..Y_{(d+1)²−1} at the direction (x, y, z) (Y_0 = C0). Only the first (degree+1)²
// entries are written. T is a scalar or an Eigen array of lanes.
template <typename T>
void ShBasis(int degree, const T& x, const T& y, const T& z, std::array<T, kMaxShBasis>* basis) {
  using S = typename LaneScalar<T>::type;
  std::array<T, kMaxShBasis>& b = *basis;
  b[0] = LaneConstant<T>(S(kShC0));
  if (degree < 1) return;
  const S c1 = S(kShC1);
  b[1] = -c1 * y;
  b[2] = c1 * z;
  b[3] = -c1 * x;
  if (degree < 2) return;
  const T xx = x * x, yy = y * y, zz = z * z;
  const T xy = x * y, yz = y * z, xz = x * z;
  b[4] = S(kShC2[0]) * xy;
  b[5] = S(kShC2[1]) * yz;
  b[6] = S(kShC2[2]) * (S(2) * zz - xx - yy);
  b[7] = S(kShC2[3]) * xz;
  b[8] = S(kShC2[4]) * (xx - yy);
  if (degree < 3) return;
  b[9] = S(kShC3[0]) * y * (S(3) * xx - yy);
  b[10] = S(kShC3[1]) * xy * z;
  b[11] = S(kShC3[2]) * y * (S(4) * zz - xx - yy);
  b[12] = S(kShC3[3]) * z * (S(2) * zz - S(3) * xx - S(3) * yy);
  b[13] = S(kShC3[4]) * x * (S(4) * zz - xx - yy);
  b[14] = S(kShC3[5]) * z * (xx - yy);
  b[15] = S(kShC3[6]) * x * (xx - S(3) * yy);
}

template <typename T>
void ShBasis(int degree, const Vec3<T>& dir, std::array<T, kMaxShBasis>* basis) {
  ShBasis(degree, dir[0], dir[1], dir[2], basis);
}

// Σ_k v_Y_k ∇Y_k(dir), the gradients of the basis polynomials of ShBasis as functions of
// (x, y, z) in R³ (the unit-norm constraint is ViewDirectionVjp's business). v_basis[0]
// is not read (Y_0 is constant).
template <typename T>
Vec3<T> ShBasisVjp(int degree, const Vec3<T>& dir, const std::array<T, kMaxShBasis>& v_basis) {
  Vec3<T> v_dir = Vec3<T>::Zero();
  if (degree < 1) return v_dir;
  const std::array<T, kMaxShBasis>& g = v_basis;
  const T x = dir[0], y = dir[1], z = dir[2];
  const T c1 = T(kShC1);
  v_dir[0] += -c1 * g[3];
  v_dir[1] += -c1 * g[1];
  v_dir[2] += c1 * g[2];
  if (degree < 2) return v_dir;
  const T xx = x * x, yy = y * y, zz = z * z;
  const T c2_0 = T(kShC2[0]), c2_1 = T(kShC2[1]), c2_2 = T(kShC2[2]), c2_3 = T(kShC2[3]),
          c2_4 = T(kShC2[4]);
  // Y4 = c xy, Y5 = c yz, Y6 = c (2z² − x² − y²), Y7 = c xz, Y8 = c (x² − y²).
  v_dir[0] += c2_0 * y * g[4] - T(2) * c2_2 * x * g[6] + c2_3 * z * g[7] + T(2) * c2_4 * x * g[8];
  v_dir[1] += c2_0 * x * g[4] + c2_1 * z * g[5] - T(2) * c2_2 * y * g[6] - T(2) * c2_4 * y * g[8];
  v_dir[2] += c2_1 * y * g[5] + T(4) * c2_2 * z * g[6] + c2_3 * x * g[7];
  if (degree < 3) return v_dir;
  const T c3_0 = T(kShC3[0]), c3_1 = T(kShC3[1]), c3_2 = T(kShC3[2]), c3_3 = T(kShC3[3]),
          c3_4 = T(kShC3[4]), c3_5 = T(kShC3[5]), c3_6 = T(kShC3[6]);
  // Y9 = c y(3x² − y²), Y10 = c xyz, Y11 = c y(4z² − x² − y²), Y12 = c z(2z² − 3x² − 3y²),
  // Y13 = c x(4z² − x² − y²), Y14 = c z(x² − y²), Y15 = c x(x² − 3y²).
  v_dir[0] += T(6) * c3_0 * x * y * g[9] + c3_1 * y * z * g[10] - T(2) * c3_2 * x * y * g[11] -
              T(6) * c3_3 * x * z * g[12] + c3_4 * (T(4) * zz - T(3) * xx - yy) * g[13] +
              T(2) * c3_5 * x * z * g[14] + T(3) * c3_6 * (xx - yy) * g[15];
  v_dir[1] += T(3) * c3_0 * (xx - yy) * g[9] + c3_1 * x * z * g[10] +
              c3_2 * (T(4) * zz - xx - T(3) * yy) * g[11] - T(6) * c3_3 * y * z * g[12] -
              T(2) * c3_4 * x * y * g[13] - T(2) * c3_5 * y * z * g[14] -
              T(6) * c3_6 * x * y * g[15];
  v_dir[2] += c3_1 * x * y * g[10] + T(8) * c3_2 * y * z * g[11] +
              T(3) * c3_3 * (T(2) * zz - xx - yy) * g[12] + T(8) * c3_4 * x * z * g[13] +
              c3_5 * (xx - yy) * g[14];
  return v_dir;
}

// 0.5 + C0·f_dc + Σ_k Y_k c_k per channel, before the clamp.
template <typename T>
Vec3<T> ShColorUnclamped(int degree, const Vec3<T>& dir, const T* f_dc /*[3]*/,
                         const T* sh_rest /*[3K]*/) {
  Vec3<T> rgb(T(0.5) + T(kShC0) * f_dc[0], T(0.5) + T(kShC0) * f_dc[1],
              T(0.5) + T(kShC0) * f_dc[2]);
  if (degree == 0) return rgb;  // RGB / SH0 fast path: no basis, no direction
  std::array<T, kMaxShBasis> y;
  ShBasis(degree, dir, &y);
  const int num_rest = ShRestCoefficients(degree);
  for (int k = 0; k < num_rest; ++k) {
    const T* c = sh_rest + 3 * k;
    rgb[0] += y[k + 1] * c[0];
    rgb[1] += y[k + 1] * c[1];
    rgb[2] += y[k + 1] * c[2];
  }
  return rgb;
}

// The view-dependent colour, clamped at 0. sh_rest may be null at degree 0.
template <typename T>
Vec3<T> ShColor(int degree, const Vec3<T>& dir, const T* f_dc /*[3]*/, const T* sh_rest /*[3K]*/) {
  return ShColorUnclamped(degree, dir, f_dc, sh_rest).cwiseMax(T(0));
}

// VJP of ShColor. ADDS ∂L/∂f_dc to v_f_dc[3] and ∂L/∂c_k to v_sh_rest[3K] (both laid out
// like the inputs) and returns ∂L/∂dir. Per channel, with g = v_rgb masked by the clamp:
//   ∂L/∂f_dc = C0 g,   ∂L/∂c_k = Y_k g,   ∂L/∂Y_k = Σ_ch c_k,ch g_ch  → ShBasisVjp.
template <typename T>
Vec3<T> ShColorVjp(int degree, const Vec3<T>& dir, const T* f_dc /*[3]*/, const T* sh_rest /*[3K]*/,
                   const Vec3<T>& v_rgb, T* v_f_dc /*[3]*/, T* v_sh_rest /*[3K]*/) {
  std::array<T, kMaxShBasis> y;
  ShBasis(degree, dir, &y);  // Y_0 only at degree 0
  const int num_rest = ShRestCoefficients(degree);
  // The forward pass again, for the clamp mask.
  Vec3<T> raw(T(0.5) + T(kShC0) * f_dc[0], T(0.5) + T(kShC0) * f_dc[1],
              T(0.5) + T(kShC0) * f_dc[2]);
  for (int k = 0; k < num_rest; ++k) {
    const T* c = sh_rest + 3 * k;
    for (int ch = 0; ch < 3; ++ch) raw[ch] += y[k + 1] * c[ch];
  }
  Vec3<T> g;
  for (int ch = 0; ch < 3; ++ch) g[ch] = raw[ch] < T(0) ? T(0) : v_rgb[ch];
  for (int ch = 0; ch < 3; ++ch) v_f_dc[ch] += T(kShC0) * g[ch];
  if (degree == 0) return Vec3<T>::Zero();
  std::array<T, kMaxShBasis> v_y{};
  for (int k = 0; k < num_rest; ++k) {
    const T* c = sh_rest + 3 * k;
    T* v_c = v_sh_rest + 3 * k;
    for (int ch = 0; ch < 3; ++ch) v_c[ch] += y[k + 1] * g[ch];
    v_y[k + 1] = c[0] * g[0] + c[1] * g[1] + c[2] * g[2];
  }
  return ShBasisVjp(degree, dir, v_y);
}

// The map's colours seen from camera_centre (world), one rgb row per Gaussian.
void ComputeViewColors(const Gaussians& gaussians, const Vec3f& camera_centre,
                       std::span<float> rgb);  // [N, 3]

}  // namespace mgso::splat
