#pragma once
// SE3: rigid transforms x ↦ R x + t. The tangent is ξ = (υ, ω), translation first as in DSO,
// with hat(ξ) = [hat(ω) υ; 0 0] and Exp(ξ) = exp(hat(ξ)) = (Exp(ω), Jl(ω) υ). Jacobians follow
// Barfoot, State Estimation for Robotics (2017), ch. 7, whose ordering is the same.
//
// Name values for what they map (DESIGN.md): world_from_cam * p_cam = p_world.

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mgso/geometry/lie_series.h"
#include "mgso/geometry/so3.h"
#include "mgso/geometry/types.h"

namespace mgso {

template <typename T>
class SE3 {
 public:
  using Scalar = T;
  using Tangent = Vec6<T>;
  static constexpr int kDoF = 6;

  SE3() = default;
  SE3(const SO3<T>& rotation, const Vec3<T>& translation)
      : rotation_(rotation), translation_(translation) {}

  static SE3 Identity() { return SE3(); }

  // The rotation block is projected to the nearest rotation; the bottom row is not read.
  static SE3 FromMatrix(const Mat4<T>& m) {
    return SE3(SO3<T>::FromMatrix(m.template topLeftCorner<3, 3>()),
               m.template topRightCorner<3, 1>());
  }
  static SE3 FromMatrix3x4(const Mat34<T>& m) {
    return SE3(SO3<T>::FromMatrix(m.template leftCols<3>()), m.col(3));
  }

  static SE3 Exp(const Tangent& xi) {
    const Vec3<T> omega = xi.template tail<3>();
    return SE3(SO3<T>::Exp(omega), SO3<T>::LeftJacobian(omega) * xi.template head<3>());
  }

  // υ = Jl⁻¹(ω) t, with ω = Log(R) of angle in [0, π].
  Tangent Log() const {
    const Vec3<T> omega = rotation_.Log();
    Tangent xi;
    xi.template head<3>() = SO3<T>::LeftJacobianInverse(omega) * translation_;
    xi.template tail<3>() = omega;
    return xi;
  }

  SE3 Inverse() const {
    const SO3<T> inverse_rotation = rotation_.Inverse();
    return SE3(inverse_rotation, -(inverse_rotation * translation_));
  }

  SE3 operator*(const SE3& other) const {
    return SE3(rotation_ * other.rotation_, rotation_ * other.translation_ + translation_);
  }
  SE3& operator*=(const SE3& other) {
    *this = *this * other;
    return *this;
  }
  Vec3<T> operator*(const Vec3<T>& p) const { return rotation_ * p + translation_; }

  Mat4<T> matrix() const {
    Mat4<T> m = Mat4<T>::Identity();
    m.template topLeftCorner<3, 3>() = rotation_.matrix();
    m.template topRightCorner<3, 1>() = translation_;
    return m;
  }
  Mat34<T> matrix3x4() const {
    Mat34<T> m;
    m.template leftCols<3>() = rotation_.matrix();
    m.col(3) = translation_;
    return m;
  }

  // Exp(Adj ξ) = T Exp(ξ) T⁻¹ with Adj = [R hat(t)R; 0 R] in the (υ, ω) ordering.
  Mat6<T> Adjoint() const {
    const Mat3<T> r = rotation_.matrix();
    Mat6<T> adjoint;
    adjoint.template topLeftCorner<3, 3>() = r;
    adjoint.template topRightCorner<3, 3>() = ::mgso::Hat(translation_) * r;
    adjoint.template bottomLeftCorner<3, 3>().setZero();
    adjoint.template bottomRightCorner<3, 3>() = r;
    return adjoint;
  }

  const SO3<T>& rotation() const { return rotation_; }
  Mat3<T> rotation_matrix() const { return rotation_.matrix(); }
  const Quat<T>& unit_quaternion() const { return rotation_.unit_quaternion(); }
  const Vec3<T>& translation() const { return translation_; }
  void set_rotation(const SO3<T>& rotation) { rotation_ = rotation; }
  void set_translation(const Vec3<T>& translation) { translation_ = translation; }

  template <typename U>
  SE3<U> cast() const {
    return SE3<U>(rotation_.template cast<U>(), translation_.template cast<U>());
  }

  static Mat4<T> Hat(const Tangent& xi) {
    Mat4<T> m = Mat4<T>::Zero();
    m.template topLeftCorner<3, 3>() = ::mgso::Hat(xi.template tail<3>());
    m.template topRightCorner<3, 1>() = xi.template head<3>();
    return m;
  }
  static Tangent Vee(const Mat4<T>& m) {
    Tangent xi;
    xi.template head<3>() = m.template topRightCorner<3, 1>();
    xi.template tail<3>() = ::mgso::Vee(m.template topLeftCorner<3, 3>());
    return xi;
  }

  // ∂(Exp(δ) p)/∂δ at δ = 0, that is [I, -hat(p)]. For a transformed point pass p = T x: this
  // is then ∂(Exp(δ) T x)/∂δ, the left-perturbation Jacobian of the point action.
  static Mat36<T> ActionJacobian(const Vec3<T>& p) {
    Mat36<T> j;
    j.template leftCols<3>().setIdentity();
    j.template rightCols<3>() = -::mgso::Hat(p);
    return j;
  }

  // Jl(ξ) = [Jl(ω) Q(υ, ω); 0 Jl(ω)] (Barfoot, ch. 7).
  static Mat6<T> LeftJacobian(const Tangent& xi) {
    const Vec3<T> rho = xi.template head<3>();
    const Vec3<T> omega = xi.template tail<3>();
    const Mat3<T> jl = SO3<T>::LeftJacobian(omega);
    return BlockTriangular(jl, QBlock(rho, omega));
  }
  // Jr(ξ) = Jl(-ξ).
  static Mat6<T> RightJacobian(const Tangent& xi) { return LeftJacobian(-xi); }
  // The inverse of the block triangle: [Jl⁻¹ -Jl⁻¹ Q Jl⁻¹; 0 Jl⁻¹].
  static Mat6<T> LeftJacobianInverse(const Tangent& xi) {
    const Vec3<T> rho = xi.template head<3>();
    const Vec3<T> omega = xi.template tail<3>();
    const Mat3<T> jl_inv = SO3<T>::LeftJacobianInverse(omega);
    return BlockTriangular(jl_inv, -jl_inv * QBlock(rho, omega) * jl_inv);
  }
  static Mat6<T> RightJacobianInverse(const Tangent& xi) { return LeftJacobianInverse(-xi); }

 private:
  // [diagonal corner; 0 diagonal].
  static Mat6<T> BlockTriangular(const Mat3<T>& diagonal, const Mat3<T>& corner) {
    Mat6<T> j;
    j.template topLeftCorner<3, 3>() = diagonal;
    j.template topRightCorner<3, 3>() = corner;
    j.template bottomLeftCorner<3, 3>().setZero();
    j.template bottomRightCorner<3, 3>() = diagonal;
    return j;
  }

  // Q(ρ, φ) = ½ P + C (ΦP + PΦ + ΦPΦ) + c₂ (ΦΦP + PΦΦ - 3ΦPΦ) + c₃ (ΦPΦΦ + ΦΦPΦ),
  // P = hat(ρ), Φ = hat(φ) (Barfoot, ch. 7).
  static Mat3<T> QBlock(const Vec3<T>& rho, const Vec3<T>& phi) {
    using std::sqrt;
    const T theta = sqrt(phi.squaredNorm());
    const Mat3<T> p = ::mgso::Hat(rho);
    const Mat3<T> f = ::mgso::Hat(phi);
    const Mat3<T> fp = f * p;
    const Mat3<T> pf = p * f;
    const Mat3<T> fpf = fp * f;
    const Mat3<T> ffp = f * fp;
    const Mat3<T> pff = pf * f;
    return T(0.5) * p + internal::ThetaMinusSinOverTheta3(theta) * (fp + pf + fpf) +
           internal::SE3QCoefficient2(theta) * (ffp + pff - T(3) * fpf) +
           internal::SE3QCoefficient3(theta) * (fpf * f + f * fpf);
  }

  SO3<T> rotation_;
  Vec3<T> translation_ = Vec3<T>::Zero();
};

using SE3d = SE3<double>;
using SE3f = SE3<float>;

}  // namespace mgso
