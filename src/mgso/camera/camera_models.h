#pragma once
// Camera projection models, templated on the scalar and without a virtual base (after Basalt):
// a std::variant holds them and std::visit dispatches.
//
// Every model is K ∘ D ∘ π: π(p) = (X/Z, Y/Z) are the normalized (undistorted) coordinates,
// D maps them to distorted normalized coordinates, and K = (fx·xd + cx, fy·yd + cy) to
// pixels. Pixel centres are at integer coordinates (OpenCV's convention); axes are OpenCV's
// (x right, y down, z forward). Parameters are [fx, fy, cx, cy, distortion...].
//
// Project() fails (returns false) for points with z <= kMinProjectionDepth and for points
// outside the model's valid domain: where the distortion stops being monotonic in the radius
// (RadTan, Equidistant), the image of the model folds back onto itself, so such points are
// rejected rather than projected to a wrong, ambiguous pixel. Unproject() returns the ray
// with z = 1 (the undistorted normalized coordinates) and fails where no valid preimage
// exists or the inversion does not converge.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

namespace mgso {

// Points closer to the image plane than this (in scene units) are not projected.
inline constexpr double kMinProjectionDepth = 1e-6;

namespace camera_internal {

// Newton inversion of the distortion: enough iterations for the strongest realistic
// distortion from the distorted point as the initial guess (typically 3-6 are used).
inline constexpr int kMaxNewtonIterations = 50;

// Convergence tolerance on the distortion residual, in normalized coordinates: ~1e-10 for
// double (far below 1e-6 px at any focal length), looser for float.
template <typename T>
T NewtonTolerance() {
  return T(1e-2) * std::sqrt(std::numeric_limits<T>::epsilon());
}

// Below this squared radius the closed forms of the radial models are replaced by their
// limits at r = 0 (the neglected terms are O(r²), i.e. below machine precision).
template <typename T>
T TinySquaredRadius() {
  return std::numeric_limits<T>::epsilon();
}

// Largest x in (0, x_limit] such that derivative(s) > 0 for all s in [0, x]: the radius up to
// which a radial distortion is monotonic. Scans in steps of x_limit / num_steps and refines
// the first sign change by bisection; returns +infinity if derivative stays positive.
template <typename T, typename F>
T FirstNonPositive(F&& derivative, T x_limit, int num_steps) {
  T previous = T(0);
  for (int i = 1; i <= num_steps; ++i) {
    const T x = x_limit * T(i) / T(num_steps);
    if (!(derivative(x) > T(0))) {
      T lo = previous;
      T hi = x;
      for (int k = 0; k < 60; ++k) {
        const T mid = T(0.5) * (lo + hi);
        if (derivative(mid) > T(0)) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
      return lo;
    }
    previous = x;
  }
  return std::numeric_limits<T>::infinity();
}

}  // namespace camera_internal

// The parts every model shares (CRTP, no virtual functions): the parameter vector
// [fx, fy, cx, cy, distortion...] and Project/Unproject as K ∘ D ∘ π, for a Derived that
// provides Distort(xy, xyd, d_xyd_d_xy, d_xyd_d_distortion) and Undistort(xyd, xy).
template <typename Derived, typename T, int kDistortion>
class CameraModelBase {
 public:
  using Scalar = T;
  static constexpr int kNumDistortion = kDistortion;
  static constexpr int kNumParams = 4 + kDistortion;
  using Vec2 = Eigen::Matrix<T, 2, 1>;
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Mat22 = Eigen::Matrix<T, 2, 2>;
  using Mat23 = Eigen::Matrix<T, 2, 3>;
  using Mat2D = Eigen::Matrix<T, 2, kNumDistortion>;
  using Mat2P = Eigen::Matrix<T, 2, kNumParams>;
  using ParamsVector = Eigen::Matrix<T, kNumParams, 1>;

  const ParamsVector& params() const { return params_; }
  T fx() const { return params_[0]; }
  T fy() const { return params_[1]; }
  T cx() const { return params_[2]; }
  T cy() const { return params_[3]; }

  // Pixel of p_cam with optional Jacobians; false for z <= kMinProjectionDepth or outside
  // the model's valid domain (the outputs are then unspecified).
  bool Project(const Vec3& p_cam, Vec2* pixel, Mat23* d_pixel_d_point = nullptr,
               Mat2P* d_pixel_d_params = nullptr) const {
    const T z = p_cam.z();
    if (!(z > T(kMinProjectionDepth))) return false;
    const T inv_z = T(1) / z;
    const Vec2 xy(p_cam.x() * inv_z, p_cam.y() * inv_z);

    Vec2 xyd;
    Mat22 d_xyd_d_xy;
    Mat2D d_xyd_d_distortion;
    if (!derived().Distort(xy, &xyd, d_pixel_d_point != nullptr ? &d_xyd_d_xy : nullptr,
                           d_pixel_d_params != nullptr ? &d_xyd_d_distortion : nullptr)) {
      return false;
    }
    *pixel = Vec2(fx() * xyd.x() + cx(), fy() * xyd.y() + cy());

    if (d_pixel_d_point != nullptr) {
      // dπ/dp = [1/z 0 −x/z; 0 1/z −y/z] with x, y normalized; then dD/dxy, then K.
      Mat23 d_xy_d_point;
      d_xy_d_point << inv_z, T(0), -xy.x() * inv_z, T(0), inv_z, -xy.y() * inv_z;
      *d_pixel_d_point = d_xyd_d_xy * d_xy_d_point;
      d_pixel_d_point->row(0) *= fx();
      d_pixel_d_point->row(1) *= fy();
    }
    if (d_pixel_d_params != nullptr) {
      d_pixel_d_params->setZero();
      (*d_pixel_d_params)(0, 0) = xyd.x();
      (*d_pixel_d_params)(1, 1) = xyd.y();
      (*d_pixel_d_params)(0, 2) = T(1);
      (*d_pixel_d_params)(1, 3) = T(1);
      if constexpr (kNumDistortion > 0) {
        d_pixel_d_params->template rightCols<kNumDistortion>() = d_xyd_d_distortion;
        d_pixel_d_params->row(0).template tail<kNumDistortion>() *= fx();
        d_pixel_d_params->row(1).template tail<kNumDistortion>() *= fy();
      }
    }
    return true;
  }

  // Ray with z = 1 through pixel (its x, y are the undistorted normalized coordinates);
  // false where the distortion cannot be inverted.
  bool Unproject(const Vec2& pixel, Vec3* ray) const {
    const Vec2 xyd((pixel.x() - cx()) / fx(), (pixel.y() - cy()) / fy());
    Vec2 xy;
    if (!derived().Undistort(xyd, &xy)) return false;
    *ray = Vec3(xy.x(), xy.y(), T(1));
    return true;
  }

 protected:
  CameraModelBase() = default;
  explicit CameraModelBase(const ParamsVector& params) : params_(params) {}

  ParamsVector params_ = ParamsVector::Zero();

 private:
  const Derived& derived() const { return static_cast<const Derived&>(*this); }
};

// ---------------------------------------------------------------------------------------
// Pinhole: no distortion. Params [fx, fy, cx, cy].
template <typename T>
class PinholeModel : public CameraModelBase<PinholeModel<T>, T, 0> {
  using Base = CameraModelBase<PinholeModel<T>, T, 0>;

 public:
  using typename Base::Mat22;
  using typename Base::Mat2D;
  using typename Base::ParamsVector;
  using typename Base::Vec2;
  static constexpr const char* kName = "Pinhole";

  PinholeModel() : Base(ParamsVector(T(1), T(1), T(0), T(0))) {}
  explicit PinholeModel(const ParamsVector& params) : Base(params) {}
  void set_params(const ParamsVector& params) { this->params_ = params; }

  bool Distort(const Vec2& undistorted, Vec2* distorted, Mat22* d_distorted_d_undistorted = nullptr,
               Mat2D* /*d_distorted_d_distortion*/ = nullptr) const {
    *distorted = undistorted;
    if (d_distorted_d_undistorted != nullptr) d_distorted_d_undistorted->setIdentity();
    return true;
  }
  bool Undistort(const Vec2& distorted, Vec2* undistorted) const {
    *undistorted = distorted;
    return true;
  }
};

// ---------------------------------------------------------------------------------------
// Radial-tangential (OpenCV's "plumb bob"). Params [fx, fy, cx, cy, k1, k2, p1, p2, k3]:
// DSO's RadTan is the k3 = 0 case (8 numbers); k3 is OpenCV's 5th coefficient (TUM RGB-D's
// published calibrations use it). With r² = x² + y² and ρ = 1 + k1 r² + k2 r⁴ + k3 r⁶:
//   xd = x ρ + 2 p1 x y + p2 (r² + 2x²)
//   yd = y ρ + p1 (r² + 2y²) + 2 p2 x y
// Valid while the radial map r ↦ r ρ(r) is increasing, d(rρ)/dr = 1 + 3k1 r² + 5k2 r⁴ +
// 7k3 r⁶ > 0 on [0, r] (scanned up to kMaxScanRadius, ≈ 89° off axis).
template <typename T>
class RadTanModel : public CameraModelBase<RadTanModel<T>, T, 5> {
  using Base = CameraModelBase<RadTanModel<T>, T, 5>;

 public:
  using typename Base::Mat22;
  using typename Base::Mat2D;
  using typename Base::ParamsVector;
  using typename Base::Vec2;
  static constexpr const char* kName = "RadTan";
  static constexpr double kMaxScanRadius = 50.0;

  RadTanModel() : RadTanModel(Identity()) {}
  explicit RadTanModel(const ParamsVector& params) : Base(params) { UpdateValidRadius(); }
  void set_params(const ParamsVector& params) {
    this->params_ = params;
    UpdateValidRadius();
  }

  T k1() const { return this->params_[4]; }
  T k2() const { return this->params_[5]; }
  T p1() const { return this->params_[6]; }
  T p2() const { return this->params_[7]; }
  T k3() const { return this->params_[8]; }
  // Normalized radius at which the radial distortion folds (+infinity if it does not).
  T max_valid_radius() const { return max_valid_radius_; }

  bool Distort(const Vec2& undistorted, Vec2* distorted, Mat22* d_distorted_d_undistorted = nullptr,
               Mat2D* d_distorted_d_distortion = nullptr) const {
    const T x = undistorted.x();
    const T y = undistorted.y();
    const T x2 = x * x;
    const T y2 = y * y;
    const T xy = x * y;
    const T r2 = x2 + y2;
    if (!(r2 < max_valid_radius_ * max_valid_radius_)) return false;
    const T r4 = r2 * r2;
    const T r6 = r4 * r2;
    const T radial = T(1) + k1() * r2 + k2() * r4 + k3() * r6;
    *distorted = Vec2(x * radial + T(2) * p1() * xy + p2() * (r2 + T(2) * x2),
                      y * radial + p1() * (r2 + T(2) * y2) + T(2) * p2() * xy);
    if (d_distorted_d_undistorted != nullptr) {
      // dρ/dx = 2x ρ_r, dρ/dy = 2y ρ_r with ρ_r = k1 + 2k2 r² + 3k3 r⁴.
      const T radial_r = k1() + T(2) * k2() * r2 + T(3) * k3() * r4;
      const T off_diagonal = T(2) * xy * radial_r + T(2) * p1() * x + T(2) * p2() * y;
      (*d_distorted_d_undistorted)(0, 0) =
          radial + T(2) * x2 * radial_r + T(2) * p1() * y + T(6) * p2() * x;
      (*d_distorted_d_undistorted)(0, 1) = off_diagonal;
      (*d_distorted_d_undistorted)(1, 0) = off_diagonal;
      (*d_distorted_d_undistorted)(1, 1) =
          radial + T(2) * y2 * radial_r + T(6) * p1() * y + T(2) * p2() * x;
    }
    if (d_distorted_d_distortion != nullptr) {
      // Columns k1, k2, p1, p2, k3.
      *d_distorted_d_distortion << x * r2, x * r4, T(2) * xy, r2 + T(2) * x2, x * r6,  //
          y * r2, y * r4, r2 + T(2) * y2, T(2) * xy, y * r6;
    }
    return true;
  }

  // Newton's method on D(xy) = xyd starting from xyd, halving the step while the residual
  // does not decrease; succeeds only once the residual is below NewtonTolerance.
  bool Undistort(const Vec2& distorted, Vec2* undistorted) const {
    const T tolerance2 =
        camera_internal::NewtonTolerance<T>() * camera_internal::NewtonTolerance<T>();
    Vec2 xy = distorted;
    Vec2 value;
    Mat22 jacobian;
    if (!Distort(xy, &value, &jacobian)) {
      // The distorted point lies beyond the fold radius; start inside the valid disc.
      xy = distorted * (T(0.5) * max_valid_radius_ / distorted.norm());
      if (!Distort(xy, &value, &jacobian)) return false;
    }
    Vec2 residual = value - distorted;
    for (int iteration = 0; iteration < camera_internal::kMaxNewtonIterations; ++iteration) {
      if (residual.squaredNorm() < tolerance2) break;
      if (!(jacobian.determinant() > T(0))) return false;  // Singular or folded.
      const Vec2 step = jacobian.inverse() * residual;
      bool improved = false;
      T scale = T(1);
      for (int halving = 0; halving < 30 && !improved; ++halving, scale *= T(0.5)) {
        const Vec2 candidate = xy - scale * step;
        Vec2 candidate_value;
        Mat22 candidate_jacobian;
        if (!Distort(candidate, &candidate_value, &candidate_jacobian)) continue;
        const Vec2 candidate_residual = candidate_value - distorted;
        if (candidate_residual.squaredNorm() < residual.squaredNorm()) {
          xy = candidate;
          residual = candidate_residual;
          jacobian = candidate_jacobian;
          improved = true;
        }
      }
      if (!improved) break;
    }
    if (!(residual.squaredNorm() < tolerance2)) return false;
    // One more (quadratically convergent) step takes xy to machine precision.
    Vec2 polished_value;
    const Vec2 polished = xy - jacobian.inverse() * residual;
    if (Distort(polished, &polished_value) &&
        (polished_value - distorted).squaredNorm() <= residual.squaredNorm()) {
      xy = polished;
    }
    *undistorted = xy;
    return true;
  }

 private:
  static ParamsVector Identity() {
    ParamsVector params = ParamsVector::Zero();
    params[0] = params[1] = T(1);
    return params;
  }

  void UpdateValidRadius() {
    const T k1v = k1();
    const T k2v = k2();
    const T k3v = k3();
    max_valid_radius_ = camera_internal::FirstNonPositive<T>(
        [&](T r) {
          const T r2 = r * r;
          return T(1) + r2 * (T(3) * k1v + r2 * (T(5) * k2v + r2 * T(7) * k3v));
        },
        T(kMaxScanRadius), 50000);
  }

  T max_valid_radius_ = std::numeric_limits<T>::infinity();
};

// ---------------------------------------------------------------------------------------
// Equidistant fisheye (Kannala-Brandt with 4 coefficients, OpenCV's fisheye model). Params
// [fx, fy, cx, cy, k1, k2, k3, k4]. θ = atan(r) is the angle off the optical axis,
//   θd = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸),  (xd, yd) = (θd / r) (x, y).
// Valid for θ < 90° (z > 0) while θd(θ) is increasing.
template <typename T>
class EquidistantModel : public CameraModelBase<EquidistantModel<T>, T, 4> {
  using Base = CameraModelBase<EquidistantModel<T>, T, 4>;

 public:
  using typename Base::Mat22;
  using typename Base::Mat2D;
  using typename Base::ParamsVector;
  using typename Base::Vec2;
  static constexpr const char* kName = "EquiDistant";

  EquidistantModel() : EquidistantModel(Identity()) {}
  explicit EquidistantModel(const ParamsVector& params) : Base(params) { UpdateValidAngle(); }
  void set_params(const ParamsVector& params) {
    this->params_ = params;
    UpdateValidAngle();
  }

  T k1() const { return this->params_[4]; }
  T k2() const { return this->params_[5]; }
  T k3() const { return this->params_[6]; }
  T k4() const { return this->params_[7]; }
  // Angle off axis (radians) below which the model is valid: min(π/2, first fold).
  T max_valid_angle() const { return max_valid_angle_; }

  // θd(θ) and, optionally, dθd/dθ.
  T DistortAngle(T theta, T* d_theta_d_d_theta = nullptr) const {
    const T t2 = theta * theta;
    if (d_theta_d_d_theta != nullptr) {
      *d_theta_d_d_theta =
          T(1) + t2 * (T(3) * k1() + t2 * (T(5) * k2() + t2 * (T(7) * k3() + t2 * T(9) * k4())));
    }
    return theta * (T(1) + t2 * (k1() + t2 * (k2() + t2 * (k3() + t2 * k4()))));
  }

  bool Distort(const Vec2& undistorted, Vec2* distorted, Mat22* d_distorted_d_undistorted = nullptr,
               Mat2D* d_distorted_d_distortion = nullptr) const {
    const T x = undistorted.x();
    const T y = undistorted.y();
    const T r2 = x * x + y * y;
    if (r2 < camera_internal::TinySquaredRadius<T>()) {
      // θd / r → 1 on the axis; the neglected terms are O(r²).
      *distorted = undistorted;
      if (d_distorted_d_undistorted != nullptr) d_distorted_d_undistorted->setIdentity();
      if (d_distorted_d_distortion != nullptr) d_distorted_d_distortion->setZero();
      return true;
    }
    const T r = std::sqrt(r2);
    const T theta = std::atan(r);
    if (!(theta < max_valid_angle_)) return false;
    T d_theta_d_d_theta;
    const T theta_d = DistortAngle(theta, &d_theta_d_d_theta);
    const T s = theta_d / r;
    *distorted = Vec2(s * x, s * y);
    if (d_distorted_d_undistorted != nullptr) {
      // d(s x)/dx = s + x² (ds/dr) / r with ds/dr = (θd'(θ) / (1 + r²) − s) / r.
      const T ds_dr_over_r = (d_theta_d_d_theta / (T(1) + r2) - s) / r2;
      *d_distorted_d_undistorted << s + x * x * ds_dr_over_r, x * y * ds_dr_over_r,
          x * y * ds_dr_over_r, s + y * y * ds_dr_over_r;
    }
    if (d_distorted_d_distortion != nullptr) {
      // dθd/dk_i = θ^(2i+1), along the unit radial direction.
      const T t2 = theta * theta;
      const T t3 = theta * t2;
      const T t5 = t3 * t2;
      const T t7 = t5 * t2;
      const T t9 = t7 * t2;
      const T ux = x / r;
      const T uy = y / r;
      *d_distorted_d_distortion << ux * t3, ux * t5, ux * t7, ux * t9,  //
          uy * t3, uy * t5, uy * t7, uy * t9;
    }
    return true;
  }

  // Solves θd(θ) = |xyd| on the monotonic branch [0, max_valid_angle) by Newton's method,
  // falling back to bisection when a step leaves the bracket; then x = xd tan(θ) / θd.
  bool Undistort(const Vec2& distorted, Vec2* undistorted) const {
    const T theta_d = distorted.norm();
    if (theta_d * theta_d < camera_internal::TinySquaredRadius<T>()) {
      *undistorted = distorted;
      return true;
    }
    T lo = T(0);
    T hi = max_valid_angle_;
    if (!(theta_d < DistortAngle(hi))) return false;  // Beyond the model's field of view.
    const T tolerance = camera_internal::NewtonTolerance<T>();
    T theta = theta_d < hi ? theta_d : T(0.5) * (lo + hi);
    for (int iteration = 0; iteration < 2 * camera_internal::kMaxNewtonIterations; ++iteration) {
      T derivative;
      const T residual = DistortAngle(theta, &derivative) - theta_d;
      if (std::abs(residual) < tolerance) {
        // One more (quadratically convergent) step takes θ to machine precision, which
        // matters near 90° where x = tan θ amplifies its error.
        if (derivative > T(0)) theta -= residual / derivative;
        if (!(theta >= T(0) && theta < max_valid_angle_)) return false;
        *undistorted = distorted * (std::tan(theta) / theta_d);
        return true;
      }
      if (residual < T(0)) {
        lo = theta;
      } else {
        hi = theta;
      }
      const T newton = theta - residual / derivative;
      theta = (derivative > T(0) && newton > lo && newton < hi) ? newton : T(0.5) * (lo + hi);
    }
    return false;
  }

 private:
  static ParamsVector Identity() {
    ParamsVector params = ParamsVector::Zero();
    params[0] = params[1] = T(1);
    return params;
  }

  void UpdateValidAngle() {
    const T k1v = k1();
    const T k2v = k2();
    const T k3v = k3();
    const T k4v = k4();
    const T half_pi = T(0.5) * T(EIGEN_PI);
    const T fold = camera_internal::FirstNonPositive<T>(
        [&](T theta) {
          const T t2 = theta * theta;
          return T(1) + t2 * (T(3) * k1v + t2 * (T(5) * k2v + t2 * (T(7) * k3v + t2 * T(9) * k4v)));
        },
        half_pi, 20000);
    max_valid_angle_ = std::min(fold, half_pi);
  }

  T max_valid_angle_ = T(0.5) * T(EIGEN_PI);
};

// ---------------------------------------------------------------------------------------
// FOV / ATAN model (Devernay & Faugeras 2001), DSO's "FOV". Params [fx, fy, cx, cy, ω]:
//   rd = atan(2 r tan(ω/2)) / ω,  (xd, yd) = (rd / r) (x, y),
// inverse r = tan(rd ω) / (2 tan(ω/2)), defined for rd ω < π/2. ω → 0 is the pinhole limit
// (rd / r = 1 + ω² (1/12 − r²/3) + O(ω⁴)); ω should lie in [0, π).
template <typename T>
class FovModel : public CameraModelBase<FovModel<T>, T, 1> {
  using Base = CameraModelBase<FovModel<T>, T, 1>;

 public:
  using typename Base::Mat22;
  using typename Base::Mat2D;
  using typename Base::ParamsVector;
  using typename Base::Vec2;
  static constexpr const char* kName = "FOV";
  // Below this |ω| the series of the pinhole limit is used (its error is O(ω⁴)); above it
  // the closed form loses at most ~ε/ω to cancellation.
  static constexpr double kSmallOmega = 1e-5;

  FovModel() : Base(ParamsVector(T(1), T(1), T(0), T(0), T(0))) {}
  explicit FovModel(const ParamsVector& params) : Base(params) {}
  void set_params(const ParamsVector& params) { this->params_ = params; }

  T omega() const { return this->params_[4]; }

  bool Distort(const Vec2& undistorted, Vec2* distorted, Mat22* d_distorted_d_undistorted = nullptr,
               Mat2D* d_distorted_d_distortion = nullptr) const {
    const T x = undistorted.x();
    const T y = undistorted.y();
    const T r2 = x * x + y * y;
    const T w = omega();
    T s;             // rd / r
    T ds_dr_over_r;  // (ds/dr) / r
    T ds_dw;         // ds/dω
    if (std::abs(w) < T(kSmallOmega)) {
      const T c = T(1) / T(12) - r2 / T(3);
      s = T(1) + w * w * c;
      ds_dr_over_r = T(-2) * w * w / T(3);
      ds_dw = T(2) * w * c;
    } else {
      const T t = std::tan(T(0.5) * w);
      const T dt_dw = T(0.5) * (T(1) + t * t);
      if (r2 < camera_internal::TinySquaredRadius<T>()) {
        // atan(2rt) / r = 2t − (8/3) t³ r² + O(r⁴) on the axis.
        s = T(2) * t / w;
        ds_dr_over_r = T(-16) * t * t * t / (T(3) * w);
        ds_dw = T(2) * dt_dw / w - T(2) * t / (w * w);
      } else {
        const T r = std::sqrt(r2);
        const T a = std::atan(T(2) * r * t) / r;  // s = a / ω
        const T denom = T(1) + T(4) * r2 * t * t;
        s = a / w;
        ds_dr_over_r = (T(2) * t / denom - a) / (w * r2);
        ds_dw = (T(2) * dt_dw / denom) / w - a / (w * w);
      }
    }
    *distorted = Vec2(s * x, s * y);
    if (d_distorted_d_undistorted != nullptr) {
      *d_distorted_d_undistorted << s + x * x * ds_dr_over_r, x * y * ds_dr_over_r,
          x * y * ds_dr_over_r, s + y * y * ds_dr_over_r;
    }
    if (d_distorted_d_distortion != nullptr) {
      *d_distorted_d_distortion << x * ds_dw, y * ds_dw;
    }
    return true;
  }

  // Closed form; false beyond the model's field of view (rd ω >= π/2).
  bool Undistort(const Vec2& distorted, Vec2* undistorted) const {
    const T w = omega();
    const T rd2 = distorted.squaredNorm();
    if (std::abs(w) < T(kSmallOmega)) {
      // Inverse of the series to the same order (r and rd differ by O(ω²)).
      *undistorted = distorted / (T(1) + w * w * (T(1) / T(12) - rd2 / T(3)));
      return true;
    }
    const T rd = std::sqrt(rd2);
    if (!(rd * std::abs(w) < T(0.5) * T(EIGEN_PI))) return false;
    const T two_t = T(2) * std::tan(T(0.5) * w);
    if (rd2 < camera_internal::TinySquaredRadius<T>()) {
      *undistorted = distorted * (w / two_t);
      return true;
    }
    *undistorted = distorted * (std::tan(rd * w) / (two_t * rd));
    return true;
  }
};

// ---------------------------------------------------------------------------------------
// Run-time choice of model.
using CameraModel = std::variant<PinholeModel<double>, RadTanModel<double>,
                                 EquidistantModel<double>, FovModel<double>>;

// A calibrated camera: its model and the size of the images it takes.
struct Camera {
  CameraModel model;
  int width = 0;
  int height = 0;
};

// Builds a model from its name (case-insensitive "Pinhole", "RadTan", "EquiDistant",
// "KannalaBrandt" (= EquiDistant), "FOV") and parameters [fx, fy, cx, cy, distortion...].
// RadTan takes 8 values (k3 = 0, DSO's form) or 9. Returns nullopt for an unknown name or
// a wrong number of parameters.
std::optional<CameraModel> MakeCameraModel(std::string_view name, std::span<const double> params);

// Pixel of p_cam; false for z <= kMinProjectionDepth or outside the model's domain. Does not
// check that the pixel lies in the image (see InImage).
bool Project(const Camera& camera, const Eigen::Vector3d& p_cam, Eigen::Vector2d* pixel);
// Ray (z = 1) through pixel; false if the model cannot invert it.
bool Unproject(const Camera& camera, const Eigen::Vector2d& pixel, Eigen::Vector3d* ray);
// True if pixel lies within [0, width − 1] × [0, height − 1], the region a bilinear lookup
// can sample.
bool InImage(const Camera& camera, const Eigen::Vector2d& pixel);

std::string ModelName(const Camera& camera);
// All parameters [fx, fy, cx, cy, distortion...] (RadTan: 9, k3 last).
std::vector<double> Params(const Camera& camera);
// [fx, fy, cx, cy].
Eigen::Vector4d Intrinsics(const Camera& camera);
bool IsPinhole(const Camera& camera);

}  // namespace mgso
