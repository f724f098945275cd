#pragma once
// Sim3: similarity transforms x ↦ s R x + t, s > 0. The tangent is ξ = (υ, ω, σ), σ = log s,
// with hat(ξ) = [σI + hat(ω) υ; 0 0] and Exp(ξ) = exp(hat(ξ)) = (e^σ, Exp(ω), W(σ, ω) υ),
// W = Σ (σI + hat(ω))^n / (n+1)! (Strasdat, Local Accuracy and Global Consistency for
// Efficient Visual SLAM, PhD thesis, 2012).

#include <cmath>
#include <stdexcept>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mgso/geometry/lie_series.h"
#include "mgso/geometry/se3.h"
#include "mgso/geometry/so3.h"
#include "mgso/geometry/types.h"

namespace mgso {

template <typename T>
class Sim3 {
 public:
  using Scalar = T;
  using Tangent = Vec7<T>;
  static constexpr int kDoF = 7;

  Sim3() = default;
  // Throws std::invalid_argument unless scale is positive and finite.
  Sim3(T scale, const SO3<T>& rotation, const Vec3<T>& translation)
      : scale_(CheckedScale(scale)), rotation_(rotation), translation_(translation) {}
  explicit Sim3(const SE3<T>& rigid)
      : scale_(T(1)), rotation_(rigid.rotation()), translation_(rigid.translation()) {}

  static Sim3 Identity() { return Sim3(); }

  // s = det(A)^(1/3) of the top-left block A = sR, whose rotation is projected to the nearest
  // one; the bottom row is not read. Throws std::invalid_argument when det(A) <= 0.
  static Sim3 FromMatrix(const Mat4<T>& m) {
    using std::cbrt;
    const Mat3<T> a = m.template topLeftCorner<3, 3>();
    const T det = a.determinant();
    if (!(det > T(0))) {
      throw std::invalid_argument("Sim3::FromMatrix: the 3x3 block has a non-positive determinant");
    }
    const T scale = cbrt(det);
    return Sim3(scale, SO3<T>::FromMatrix(a / scale), m.template topRightCorner<3, 1>());
  }

  static Sim3 Exp(const Tangent& xi) {
    using std::exp;
    const Vec3<T> omega = xi.template segment<3>(3);
    const T sigma = xi[6];
    return Sim3(exp(sigma), SO3<T>::Exp(omega), WMatrix(sigma, omega) * xi.template head<3>());
  }

  // υ = W⁻¹ t. W is invertible for θ ≤ π: its eigenvalues are a and (e^z - 1)/z for
  // z = σ ± iθ, which vanish only at σ = 0, θ = 2πk.
  Tangent Log() const {
    using std::log;
    const Vec3<T> omega = rotation_.Log();
    const T sigma = log(scale_);
    Tangent xi;
    xi.template head<3>() = WMatrix(sigma, omega).partialPivLu().solve(translation_);
    xi.template segment<3>(3) = omega;
    xi[6] = sigma;
    return xi;
  }

  Sim3 Inverse() const {
    const SO3<T> inverse_rotation = rotation_.Inverse();
    const T inverse_scale = T(1) / scale_;
    return Sim3(inverse_scale, inverse_rotation,
                -(inverse_scale * (inverse_rotation * translation_)));
  }

  Sim3 operator*(const Sim3& other) const {
    return Sim3(scale_ * other.scale_, rotation_ * other.rotation_,
                scale_ * (rotation_ * other.translation_) + translation_);
  }
  Sim3& operator*=(const Sim3& other) {
    *this = *this * other;
    return *this;
  }
  Vec3<T> operator*(const Vec3<T>& p) const { return scale_ * (rotation_ * p) + translation_; }

  Mat4<T> matrix() const {
    Mat4<T> m = Mat4<T>::Identity();
    m.template topLeftCorner<3, 3>() = scale_ * rotation_.matrix();
    m.template topRightCorner<3, 1>() = translation_;
    return m;
  }
  Mat34<T> matrix3x4() const {
    Mat34<T> m;
    m.template leftCols<3>() = scale_ * rotation_.matrix();
    m.col(3) = translation_;
    return m;
  }

  // Exp(Adj ξ) = T Exp(ξ) T⁻¹ with Adj = [sR hat(t)R -t; 0 R 0; 0 0 1] in the (υ, ω, σ)
  // ordering: conjugation maps υ to sRυ + t × Rω - σt, ω to Rω, and keeps σ.
  Mat7<T> Adjoint() const {
    const Mat3<T> r = rotation_.matrix();
    Mat7<T> adjoint = Mat7<T>::Zero();
    adjoint.template block<3, 3>(0, 0) = scale_ * r;
    adjoint.template block<3, 3>(0, 3) = ::mgso::Hat(translation_) * r;
    adjoint.template block<3, 1>(0, 6) = -translation_;
    adjoint.template block<3, 3>(3, 3) = r;
    adjoint(6, 6) = T(1);
    return adjoint;
  }

  T scale() const { return scale_; }
  T log_scale() const {
    using std::log;
    return log(scale_);
  }
  const SO3<T>& rotation() const { return rotation_; }
  Mat3<T> rotation_matrix() const { return rotation_.matrix(); }
  const Vec3<T>& translation() const { return translation_; }
  void set_scale(T scale) { scale_ = CheckedScale(scale); }
  void set_rotation(const SO3<T>& rotation) { rotation_ = rotation; }
  void set_translation(const Vec3<T>& translation) { translation_ = translation; }

  template <typename U>
  Sim3<U> cast() const {
    return Sim3<U>(static_cast<U>(scale_), rotation_.template cast<U>(),
                   translation_.template cast<U>());
  }

  static Mat4<T> Hat(const Tangent& xi) {
    Mat4<T> m = Mat4<T>::Zero();
    m.template topLeftCorner<3, 3>() =
        ::mgso::Hat(xi.template segment<3>(3)) + xi[6] * Mat3<T>::Identity();
    m.template topRightCorner<3, 1>() = xi.template head<3>();
    return m;
  }
  static Tangent Vee(const Mat4<T>& m) {
    const Mat3<T> a = m.template topLeftCorner<3, 3>();
    Tangent xi;
    xi.template head<3>() = m.template topRightCorner<3, 1>();
    xi.template segment<3>(3) = ::mgso::Vee(a);
    xi[6] = a.trace() / T(3);
    return xi;
  }

  // ∂(Exp(δ) p)/∂δ at δ = 0, that is [I, -hat(p), p]; pass p = T x for ∂(Exp(δ) T x)/∂δ.
  static Mat37<T> ActionJacobian(const Vec3<T>& p) {
    Mat37<T> j;
    j.template leftCols<3>().setIdentity();
    j.template middleCols<3>(3) = -::mgso::Hat(p);
    j.col(6) = p;
    return j;
  }

 private:
  static T CheckedScale(T scale) {
    using std::isfinite;
    if (!(scale > T(0)) || !isfinite(scale)) {
      throw std::invalid_argument("Sim3: scale must be positive and finite");
    }
    return scale;
  }

  // W = a I + b Ω + c Ω² (see internal::ComputeSim3WCoefficients).
  static Mat3<T> WMatrix(T sigma, const Vec3<T>& omega) {
    using std::sqrt;
    const internal::Sim3WCoefficients<T> w =
        internal::ComputeSim3WCoefficients(sigma, T(sqrt(omega.squaredNorm())));
    const Mat3<T> omega_hat = ::mgso::Hat(omega);
    return w.a * Mat3<T>::Identity() + w.b * omega_hat + w.c * (omega_hat * omega_hat);
  }

  T scale_ = T(1);
  SO3<T> rotation_;
  Vec3<T> translation_ = Vec3<T>::Zero();
};

using Sim3d = Sim3<double>;
using Sim3f = Sim3<float>;

}  // namespace mgso
