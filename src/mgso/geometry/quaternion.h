#pragma once
// Quaternions as datasets write them. TUM RGB-D trajectories store qx qy qz qw (scalar last);
// EuRoC ground truth stores qw qx qy qz (scalar first). Eigen's Quaternion(w, x, y, z)
// constructor is scalar first but its coeffs() are x y z w, an easy place to mix them up;
// these helpers name the order they read.

#include <cmath>
#include <stdexcept>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mgso/geometry/types.h"

namespace mgso {

// q / |q|. Throws std::invalid_argument for a zero or non-finite quaternion (a file that
// stores zeros, or a parse gone wrong).
template <typename T>
Quat<T> NormalizedQuaternion(const Quat<T>& q) {
  using std::isfinite;
  const T norm = q.norm();
  if (!(norm > T(0)) || !isfinite(norm)) {
    throw std::invalid_argument("quaternion has zero or non-finite norm");
  }
  return Quat<T>(q.coeffs() / norm);
}

// q and -q are the same rotation; the representative with w >= 0 makes written files and test
// comparisons unique. At w = 0 the first non-zero of x, y, z is made positive.
template <typename T>
Quat<T> CanonicalQuaternion(const Quat<T>& q) {
  bool flip = q.w() < T(0);
  if (q.w() == T(0)) {
    for (int i = 0; i < 3; ++i) {
      if (q.vec()[i] != T(0)) {
        flip = q.vec()[i] < T(0);
        break;
      }
    }
  }
  return flip ? Quat<T>(-q.coeffs()) : q;
}

// TUM order (qx, qy, qz, qw), normalized.
inline Quatd QuaternionFromXyzw(double x, double y, double z, double w) {
  return NormalizedQuaternion(Quatd(w, x, y, z));
}
inline Quatd QuaternionFromXyzw(const Vec4d& xyzw) {
  return QuaternionFromXyzw(xyzw[0], xyzw[1], xyzw[2], xyzw[3]);
}
inline Vec4d QuaternionToXyzw(const Quatd& q) { return Vec4d(q.x(), q.y(), q.z(), q.w()); }

// EuRoC order (qw, qx, qy, qz), normalized.
inline Quatd QuaternionFromWxyz(double w, double x, double y, double z) {
  return NormalizedQuaternion(Quatd(w, x, y, z));
}
inline Quatd QuaternionFromWxyz(const Vec4d& wxyz) {
  return QuaternionFromWxyz(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
}
inline Vec4d QuaternionToWxyz(const Quatd& q) { return Vec4d(q.w(), q.x(), q.y(), q.z()); }

}  // namespace mgso
