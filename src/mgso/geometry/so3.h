#pragma once
// SO3: 3D rotations stored as a unit quaternion. The tangent is the rotation vector ω
// (angle θ = |ω| about ω/θ); Exp(ω) = exp(hat(ω)). Jacobians follow Barfoot, State
// Estimation for Robotics (2017), ch. 7: Exp(φ + δ) ≈ Exp(Jl(φ) δ) Exp(φ) ≈ Exp(φ) Exp(Jr(φ) δ).

#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mgso/geometry/lie_series.h"
#include "mgso/geometry/types.h"

namespace mgso {

// hat(v) w = v × w.
template <typename Derived>
Mat3<typename Derived::Scalar> Hat(const Eigen::MatrixBase<Derived>& v) {
  static_assert(Derived::RowsAtCompileTime == 3 && Derived::ColsAtCompileTime == 1,
                "Hat takes a 3-vector");
  using T = typename Derived::Scalar;
  Mat3<T> m;
  m << T(0), -v[2], v[1],  //
      v[2], T(0), -v[0],   //
      -v[1], v[0], T(0);
  return m;
}

// Inverse of Hat. Reads the skew-symmetric part, so a nearly skew matrix maps to the nearest
// skew one.
template <typename Derived>
Vec3<typename Derived::Scalar> Vee(const Eigen::MatrixBase<Derived>& m) {
  static_assert(Derived::RowsAtCompileTime == 3 && Derived::ColsAtCompileTime == 3,
                "Vee takes a 3x3 matrix");
  using T = typename Derived::Scalar;
  return T(0.5) * Vec3<T>(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

template <typename T>
class SO3 {
 public:
  using Scalar = T;
  using Tangent = Vec3<T>;
  static constexpr int kDoF = 3;

  SO3() = default;

  static SO3 Identity() { return SO3(); }

  // Throws std::invalid_argument for a zero or non-finite quaternion.
  static SO3 FromQuaternion(const Quat<T>& q) {
    using std::isfinite;
    const T norm = q.norm();
    if (!(norm > T(0)) || !isfinite(norm)) {
      throw std::invalid_argument("SO3::FromQuaternion: quaternion has zero or non-finite norm");
    }
    return SO3(Quat<T>(q.coeffs() / norm));
  }

  // The rotation nearest to m in the Frobenius norm, U diag(1, 1, det(U Vᵀ)) Vᵀ for m = U S Vᵀ
  // (orthogonal Procrustes), so a matrix that drifted from orthonormality is repaired.
  static SO3 FromMatrix(const Mat3<T>& m) {
    const Eigen::JacobiSVD<Mat3<T>> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Mat3<T> u = svd.matrixU();
    const Mat3<T>& v = svd.matrixV();
    if ((u * v.transpose()).determinant() < T(0)) u.col(2) = -u.col(2);
    const Mat3<T> r = u * v.transpose();
    return SO3(Quat<T>(r).normalized());
  }

  // q = (cos(θ/2), sin(θ/2) ω/θ).
  static SO3 Exp(const Tangent& omega) {
    using std::cos;
    using std::sqrt;
    const T half_theta = sqrt(omega.squaredNorm()) / T(2);
    const T k = T(0.5) * internal::SinOverTheta(half_theta);  // sin(θ/2) / θ
    Quat<T> q(cos(half_theta), k * omega.x(), k * omega.y(), k * omega.z());
    q.normalize();
    return SO3(q);
  }

  // The rotation vector with angle in [0, π]; at θ = π either of the two opposite vectors
  // is returned, both being exact.
  Tangent Log() const {
    using std::atan2;
    using std::sqrt;
    // q and -q are the same rotation; w ≥ 0 picks the angle in [0, π].
    T w = q_.w();
    Vec3<T> v = q_.vec();
    if (w < T(0)) {
      w = -w;
      v = -v;
    }
    const T n2 = v.squaredNorm();
    const T n = sqrt(n2);
    // θ = 2 atan2(|v|, w) is accurate at both ends, where acos(w) and asin(|v|) are not.
    T k;  // θ / |v|
    if (n2 < std::numeric_limits<T>::epsilon()) {
      // 2 atan(n/w)/n = (2/w)(1 - n²/(3w²) + O(n⁴)); here w ≈ 1.
      k = T(2) / w * (T(1) - n2 / (T(3) * w * w));
    } else {
      k = T(2) * atan2(n, w) / n;
    }
    return k * v;
  }

  SO3 Inverse() const { return SO3(q_.conjugate()); }

  Mat3<T> matrix() const { return q_.toRotationMatrix(); }
  const Quat<T>& unit_quaternion() const { return q_; }

  // R hat(ω) Rᵀ = hat(R ω).
  Mat3<T> Adjoint() const { return matrix(); }

  // Renormalized after each product so that long chains do not drift off the unit sphere.
  SO3 operator*(const SO3& other) const { return SO3((q_ * other.q_).normalized()); }
  SO3& operator*=(const SO3& other) {
    q_ = (q_ * other.q_).normalized();
    return *this;
  }
  Vec3<T> operator*(const Vec3<T>& p) const { return q_ * p; }

  template <typename U>
  SO3<U> cast() const {
    return SO3<U>(q_.template cast<U>().normalized());
  }

  static Mat3<T> Hat(const Tangent& omega) { return ::mgso::Hat(omega); }
  static Tangent Vee(const Mat3<T>& m) { return ::mgso::Vee(m); }

  // Jl(φ) = I + B(θ) Φ + C(θ) Φ² (Barfoot, ch. 7).
  static Mat3<T> LeftJacobian(const Tangent& phi) {
    return JacobianFromCoefficients(phi, internal::OneMinusCosOverTheta2(Norm(phi)),
                                    internal::ThetaMinusSinOverTheta3(Norm(phi)));
  }
  // Jr(φ) = Jl(-φ).
  static Mat3<T> RightJacobian(const Tangent& phi) { return LeftJacobian(-phi); }
  // Jl⁻¹(φ) = I - ½ Φ + D(θ) Φ² (Barfoot, ch. 7).
  static Mat3<T> LeftJacobianInverse(const Tangent& phi) {
    return JacobianFromCoefficients(phi, T(-0.5), internal::InverseJacobianCoefficient(Norm(phi)));
  }
  static Mat3<T> RightJacobianInverse(const Tangent& phi) { return LeftJacobianInverse(-phi); }

 private:
  template <typename>
  friend class SO3;

  explicit SO3(const Quat<T>& unit_q) : q_(unit_q) {}

  static T Norm(const Tangent& phi) {
    using std::sqrt;
    return sqrt(phi.squaredNorm());
  }
  // I + k1 Φ + k2 Φ², with Φ² = φφᵀ - θ² I.
  static Mat3<T> JacobianFromCoefficients(const Tangent& phi, T k1, T k2) {
    const Mat3<T> phi_hat = ::mgso::Hat(phi);
    return Mat3<T>::Identity() + k1 * phi_hat + k2 * (phi_hat * phi_hat);
  }

  Quat<T> q_ = Quat<T>::Identity();
};

using SO3d = SO3<double>;
using SO3f = SO3<float>;

}  // namespace mgso
