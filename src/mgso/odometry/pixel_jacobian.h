#pragma once
// The derivatives of a projected point with respect to the pose, shared by the coarse
// tracker, the initializer and the window residual (DSO writes them out in each).
//
// A point p = (x, y, z) in the target camera, its normalized coordinates u = x/z, v = y/z,
// ρ = 1/z (the host's inverse depth over its depth in the target), and a left increment
// T ← Exp(ξ)·T with ξ = (υ, ω): translation first, then rotation. Then
//   d(u, v)/dξ = [ρ, 0, −ρu, −uv, 1+u², −v;
//                 0, ρ, −ρv, −(1+v²), uv, u]
// and the pixel (fx·u + cx, fy·v + cy) scales the rows by fx and fy. Tested against finite
// differences (pixel_jacobian_test.cc).

#include <array>
#include <type_traits>

#include <Eigen/Core>

namespace mgso::odometry {

// d pixel / dξ, 2×6 (rows: column, row of the pixel).
template <class T>
Eigen::Matrix<T, 2, 6> PixelFromPoseJacobian(T fx, T fy, T u, T v, T rho) {
  Eigen::Matrix<T, 2, 6> j;
  j << fx * rho, 0, -fx * rho * u, -fx * u * v, fx * (1 + u * u), -fx * v,  //
      0, fy * rho, -fy * rho * v, -fy * (1 + v * v), fy * u * v, fy * u;
  return j;
}

// d I(pixel) / dξ for an image gradient (gx, gy) already multiplied by (fx, fy): the row
// [gx gy]·d(u, v)/dξ, written out. T may be a scalar or a SIMD vector of pattern pixels
// (pattern_lanes.h), so it returns the six entries as an array.
template <class T>
std::array<T, 6> IntensityFromPoseRow(T gx, T gy, T u, T v, T rho) {
  T one;  // a scalar 1, or a vector of them
  if constexpr (std::is_arithmetic_v<T>) {
    one = T(1);
  } else {
    one = T{} + 1.0f;
  }
  // (The order of the terms is the initializer's, whose results it keeps bit for bit.)
  return {rho * gx,
          rho * gy,
          -rho * (u * gx + v * gy),
          -u * v * gx - (one + v * v) * gy,
          (one + u * u) * gx + u * v * gy,
          -v * gx + u * gy};
}

}  // namespace mgso::odometry
