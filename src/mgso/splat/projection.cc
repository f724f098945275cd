#include "mgso/splat/projection.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>

#include "mgso/splat/covariance.h"
#include "mgso/splat/spherical_harmonics.h"
#include "mgso/util/error.h"
#include "mgso/util/options.h"

namespace mgso::splat {

void ProjectionOptions::Validate(std::string_view at) const {
  Require(std::isfinite(near_plane) && near_plane > 0, at, "near_plane", "must be positive");
  Require(far_plane > near_plane, at, "far_plane", "must exceed near_plane");
  Require(std::isfinite(dilation) && dilation >= 0, at, "dilation", "must be non-negative");
  Require(std::isfinite(fov_clamp) && fov_clamp > 0, at, "fov_clamp", "must be positive");
  Require(min_alpha > 0 && min_alpha < 1, at, "min_alpha", "must be in (0, 1)");
}

// ---------------------------------------------------------------------------------------
// Per-Gaussian stages.

template <typename T>
ProjectionCamera<T> MakeProjectionCamera(const View& view, const ProjectionOptions& options) {
  const PinholeCamera& k = view.camera;
  const Mat3d w = view.cam_from_world.rotation_matrix();
  const Vec3d t = view.cam_from_world.translation();
  ProjectionCamera<T> camera;
  camera.rotation = w.cast<T>();
  camera.translation = t.cast<T>();
  camera.centre = (-(w.transpose() * t)).cast<T>();
  camera.fx = static_cast<T>(k.fx);
  camera.fy = static_cast<T>(k.fy);
  camera.cx = static_cast<T>(k.cx);
  camera.cy = static_cast<T>(k.cy);
  // tan(fov_x / 2) = W / (2 fx).
  camera.clamp_x = static_cast<T>(static_cast<double>(options.fov_clamp) * k.width / (2.0 * k.fx));
  camera.clamp_y = static_cast<T>(static_cast<double>(options.fov_clamp) * k.height / (2.0 * k.fy));
  camera.width = k.width;
  camera.height = k.height;
  return camera;
}

template <typename T>
Mat3<T> CovarianceToCamera(const Mat3<T>& rotation, const Mat3<T>& covariance) {
  return rotation * covariance * rotation.transpose();
}

// dΣ_c = W dΣ Wᵀ: ⟨V, W dΣ Wᵀ⟩ = ⟨Wᵀ V W, dΣ⟩.
template <typename T>
Mat3<T> CovarianceToCameraVjp(const Mat3<T>& rotation, const Mat3<T>& v_covariance_cam) {
  return rotation.transpose() * v_covariance_cam * rotation;
}

namespace {

// The ray of p_cam clamped to the view cone: z·clamp(x/z, ±limit), and whether it was.
template <typename T>
T ClampedRay(T x, T z, T limit, bool* clamped) {
  const T ratio = x / z;
  *clamped = ratio < -limit || ratio > limit;
  return z * std::clamp(ratio, -limit, limit);
}

// J = ∂(u, v)/∂c at the clamped ray (x', y', z):
//   [[fx/z, 0, −fx x'/z²], [0, fy/z, −fy y'/z²]].
template <typename T>
Mat23<T> ProjectionJacobian(const ProjectionCamera<T>& camera, const Vec3<T>& p_cam, T x_ray,
                            T y_ray) {
  const T rz = T(1) / p_cam[2];
  const T rz2 = rz * rz;
  Mat23<T> j;
  j(0, 0) = camera.fx * rz;
  j(0, 1) = T(0);
  j(0, 2) = -camera.fx * x_ray * rz2;
  j(1, 0) = T(0);
  j(1, 1) = camera.fy * rz;
  j(1, 2) = -camera.fy * y_ray * rz2;
  return j;
}

template <typename T>
T Sigmoid(T x) {
  return T(1) / (T(1) + std::exp(-x));
}

template <typename T>
Mat2<T> Dilated(Mat2<T> covariance2d, T dilation) {
  covariance2d(0, 0) += dilation;
  covariance2d(1, 1) += dilation;
  return covariance2d;
}

}  // namespace

template <typename T>
PerspectiveProjection<T> PerspectiveProject(const ProjectionCamera<T>& camera, const Vec3<T>& p_cam,
                                            const Mat3<T>& covariance_cam) {
  bool clamped_x = false, clamped_y = false;
  const T x_ray = ClampedRay(p_cam[0], p_cam[2], camera.clamp_x, &clamped_x);
  const T y_ray = ClampedRay(p_cam[1], p_cam[2], camera.clamp_y, &clamped_y);
  const Mat23<T> j = ProjectionJacobian(camera, p_cam, x_ray, y_ray);
  PerspectiveProjection<T> out;
  // The mean uses the true (unclamped) point.
  const T rz = T(1) / p_cam[2];
  out.mean2d = {camera.fx * p_cam[0] * rz + camera.cx, camera.fy * p_cam[1] * rz + camera.cy};
  out.covariance2d = j * covariance_cam * j.transpose();
  return out;
}

// With u = fx x/z + cx, v = fy y/z + cy and Σ₂ = J Σ_c Jᵀ (V = ∂L/∂Σ₂):
//   ∂L/∂Σ_c = Jᵀ V J
//   dΣ₂ = dJ Σ_c Jᵀ + J Σ_c dJᵀ  →  ∂L/∂J = (V + Vᵀ) J Σ_c          (Σ_c symmetric)
//   ∂L/∂c from the mean: (fx/z·g_u, fy/z·g_v, −(fx x g_u + fy y g_v)/z²)
//   ∂L/∂c from J (J00 = fx/z, J11 = fy/z, J02 = −fx x'/z², J12 = −fy y'/z²):
//     unclamped, x' = x:    ∂J02/∂x = −fx/z²,  ∂J02/∂z = 2 fx x/z³
//     clamped, x' = z·lim:  J02 = −fx lim/z, so ∂J02/∂x = 0 and ∂J02/∂z = fx x'/z³
//   (the exact derivative, as gsplat; 3DGS zeroes the x part but keeps 2 fx x'/z³).
template <typename T>
void PerspectiveProjectVjp(const ProjectionCamera<T>& camera, const Vec3<T>& p_cam,
                           const Mat3<T>& covariance_cam, const Vec2<T>& v_mean2d,
                           const Mat2<T>& v_covariance2d, Vec3<T>* v_p_cam,
                           Mat3<T>* v_covariance_cam) {
  bool clamped_x = false, clamped_y = false;
  const T x_ray = ClampedRay(p_cam[0], p_cam[2], camera.clamp_x, &clamped_x);
  const T y_ray = ClampedRay(p_cam[1], p_cam[2], camera.clamp_y, &clamped_y);
  const Mat23<T> j = ProjectionJacobian(camera, p_cam, x_ray, y_ray);
  *v_covariance_cam = j.transpose() * v_covariance2d * j;
  const Mat23<T> v_j = (v_covariance2d + v_covariance2d.transpose()) * j * covariance_cam;

  const T fx = camera.fx, fy = camera.fy;
  const T x = p_cam[0], y = p_cam[1];
  const T rz = T(1) / p_cam[2];
  const T rz2 = rz * rz;
  const T rz3 = rz2 * rz;
  Vec3<T> v_p(fx * rz * v_mean2d[0], fy * rz * v_mean2d[1],
              -(fx * x * v_mean2d[0] + fy * y * v_mean2d[1]) * rz2);
  v_p[2] += -fx * rz2 * v_j(0, 0) - fy * rz2 * v_j(1, 1);
  if (clamped_x) {
    v_p[2] += fx * x_ray * rz3 * v_j(0, 2);
  } else {
    v_p[0] += -fx * rz2 * v_j(0, 2);
    v_p[2] += T(2) * fx * x * rz3 * v_j(0, 2);
  }
  if (clamped_y) {
    v_p[2] += fy * y_ray * rz3 * v_j(1, 2);
  } else {
    v_p[1] += -fy * rz2 * v_j(1, 2);
    v_p[2] += T(2) * fy * y * rz3 * v_j(1, 2);
  }
  *v_p_cam = v_p;
}

template <typename T>
bool CovarianceToConic(const Mat2<T>& covariance2d, Vec3<T>* conic) {
  const T a = covariance2d(0, 0), b = covariance2d(0, 1), c = covariance2d(1, 1);
  const T det = a * c - b * b;
  if (!(det > T(0)) || !(det < std::numeric_limits<T>::infinity())) return false;
  const T inv_det = T(1) / det;
  *conic = {c * inv_det, -b * inv_det, a * inv_det};
  return true;
}

// Q = Σ₂⁻¹: dQ = −Q dΣ₂ Q, so ∂L/∂Σ₂ = −Q Ĝ Q with Ĝ = [[g_A, g_B/2], [g_B/2, g_C]] the
// per-entry gradient of Q (B sits in two entries, so each gets half the full ∂L/∂B).
template <typename T>
Mat2<T> CovarianceToConicVjp(const Vec3<T>& conic, const Vec3<T>& v_conic) {
  Mat2<T> q;
  q << conic[0], conic[1], conic[1], conic[2];
  Mat2<T> g;
  g << v_conic[0], T(0.5) * v_conic[1], T(0.5) * v_conic[1], v_conic[2];
  return -(q * g * q);
}

// ---------------------------------------------------------------------------------------
// The forward pass on L Gaussians at once ("lanes"): every per-Gaussian quantity is an Eigen
// array of L values, so each operation, exp and log included, is one SIMD instruction
// sequence for all of them. The map-wide loop uses L = 16 floats; ProjectGaussian is L = 1.
//
// The stages are fused: Σ₂ = J W Σ Wᵀ Jᵀ = (J W R S)(J W R S)ᵀ, so the 2×3 factor
// F = J W R S gives Σ₂ = F Fᵀ in about a third of the flops of forming Σ and Σ_c (and is
// positive semi-definite by construction). The tests check this against the stages, and the
// VJP (which needs Σ_c) against finite differences of this function.

namespace {

template <typename T, int L>
using Lane = Eigen::Array<T, L, 1>;
template <int L>
using LaneMask = Eigen::Array<bool, L, 1>;

// L Gaussians' parameters, one lane each (or their gradients, as Gaussians holds both).
template <typename T, int L>
struct GaussianLanes {
  std::array<Lane<T, L>, 3> position;
  std::array<Lane<T, L>, 3> log_scale;
  std::array<Lane<T, L>, 4> rotation;
  Lane<T, L> opacity_logit;
  std::array<Lane<T, L>, 3> color;
  std::array<Lane<T, L>, 3 * ShRestCoefficients(kMaxShDegree)> sh_rest;  // first 3K used
};

template <typename T, int L>
struct ProjectedLanes {
  LaneMask<L> visible;
  std::array<Lane<T, L>, 2> mean2d;
  std::array<Lane<T, L>, 3> conic;
  Lane<T, L> opacity;
  std::array<Lane<T, L>, 3> rgb;
  Lane<T, L> depth;
  std::array<Lane<T, L>, 2> radius;  // whole numbers
};

// c = W μ + t.
template <typename T, int L>
std::array<Lane<T, L>, 3> CameraPointLanes(const ProjectionCamera<T>& camera,
                                           const std::array<Lane<T, L>, 3>& p) {
  std::array<Lane<T, L>, 3> c;
  for (int r = 0; r < 3; ++r) {
    const Mat3<T>& w = camera.rotation;
    c[r] = w(r, 0) * p[0] + w(r, 1) * p[1] + w(r, 2) * p[2] + camera.translation[r];
  }
  return c;
}

// 1/‖q‖ per lane, 0 for the zero quaternion (NormalizeQuaternion's rule).
template <typename T, int L>
Lane<T, L> InverseNormLanes(const std::array<Lane<T, L>, 4>& q_raw) {
  const Lane<T, L> norm2 =
      q_raw[0].square() + q_raw[1].square() + q_raw[2].square() + q_raw[3].square();
  return (norm2 > T(0)).select(norm2.sqrt().inverse(), T(0));
}

// R(q̄) of unit quaternions as nine lanes, row-major (QuaternionToRotation per lane).
template <typename T, int L>
std::array<Lane<T, L>, 9> UnitRotationLanes(const std::array<Lane<T, L>, 4>& q) {
  const Lane<T, L>&w = q[0], &x = q[1], &y = q[2], &z = q[3];
  return {
      T(1) - T(2) * (y * y + z * z), T(2) * (x * y - w * z),        T(2) * (x * z + w * y),
      T(2) * (x * y + w * z),        T(1) - T(2) * (x * x + z * z), T(2) * (y * z - w * x),
      T(2) * (x * z - w * y),        T(2) * (y * z + w * x),        T(1) - T(2) * (x * x + y * y)};
}

// R(q/‖q‖) as nine lanes, row-major.
template <typename T, int L>
std::array<Lane<T, L>, 9> RotationLanes(const std::array<Lane<T, L>, 4>& q_raw) {
  const Lane<T, L> inv_norm = InverseNormLanes(q_raw);
  return UnitRotationLanes<T, L>(
      {q_raw[0] * inv_norm, q_raw[1] * inv_norm, q_raw[2] * inv_norm, q_raw[3] * inv_norm});
}

// (a, b, c) of Σ₂ = F Fᵀ + dilation·I with F = J W R S, J at the clamped ray.
template <typename T, int L>
std::array<Lane<T, L>, 3> Covariance2DLanes(const ProjectionCamera<T>& camera,
                                            const std::array<Lane<T, L>, 3>& c,
                                            const std::array<Lane<T, L>, 9>& r,
                                            const std::array<Lane<T, L>, 3>& scale, T dilation) {
  const Lane<T, L> rz = c[2].inverse();
  const Lane<T, L> x_ray = c[2] * (c[0] * rz).max(-camera.clamp_x).min(camera.clamp_x);
  const Lane<T, L> y_ray = c[2] * (c[1] * rz).max(-camera.clamp_y).min(camera.clamp_y);
  const Lane<T, L> j00 = camera.fx * rz, j11 = camera.fy * rz;
  const Lane<T, L> j02 = -camera.fx * x_ray * rz * rz, j12 = -camera.fy * y_ray * rz * rz;
  const Mat3<T>& w = camera.rotation;
  std::array<Lane<T, L>, 3> jw0, jw1;  // the rows of J W
  for (int k = 0; k < 3; ++k) {
    jw0[k] = j00 * w(0, k) + j02 * w(2, k);
    jw1[k] = j11 * w(1, k) + j12 * w(2, k);
  }
  std::array<Lane<T, L>, 3> f0, f1;  // the rows of F = (J W) R S
  for (int k = 0; k < 3; ++k) {
    f0[k] = (jw0[0] * r[k] + jw0[1] * r[3 + k] + jw0[2] * r[6 + k]) * scale[k];
    f1[k] = (jw1[0] * r[k] + jw1[1] * r[3 + k] + jw1[2] * r[6 + k]) * scale[k];
  }
  return {f0[0].square() + f0[1].square() + f0[2].square() + dilation,
          f0[0] * f1[0] + f0[1] * f1[1] + f0[2] * f1[2],
          f1[0].square() + f1[1].square() + f1[2].square() + dilation};
}

// Extent radius per axis (see ProjectionOptions), not yet rounded up.
template <typename T, int L>
std::array<Lane<T, L>, 2> ExtentLanes(const std::array<Lane<T, L>, 3>& cov2d,
                                      const Lane<T, L>& opacity, const ProjectionOptions& options) {
  const Lane<T, L>& a = cov2d[0];
  const Lane<T, L>& b = cov2d[1];
  const Lane<T, L>& c = cov2d[2];
  if (options.opacity_aware_extent) {
    // o·exp(−k²/2) = min_alpha at k² = 2 ln(o / min_alpha) (σ units along each axis).
    const Lane<T, L> k =
        (T(2) * (opacity * (T(1) / T(options.min_alpha))).log()).sqrt().min(T(3.33));
    return {k * a.sqrt(), k * c.sqrt()};
  }
  // 3·√λ_max of [[a, b], [b, c]], with 3DGS's floor of 0.1 under the discriminant.
  const Lane<T, L> mid = T(0.5) * (a + c);
  const Lane<T, L> lambda_max = mid + (mid.square() - (a * c - b * b)).max(T(0.1)).sqrt();
  const Lane<T, L> r = T(3) * lambda_max.sqrt();
  return {r, r};
}

// rgb = max(0, 0.5 + C0 f_dc + Σ_k Y_k(dir) c_k) per lane (ShColor).
template <typename T, int L>
std::array<Lane<T, L>, 3> ColorLanes(const ProjectionCamera<T>& camera, int sh_degree,
                                     const GaussianLanes<T, L>& g) {
  std::array<Lane<T, L>, 3> rgb;
  for (int ch = 0; ch < 3; ++ch) rgb[ch] = T(0.5) + T(kShC0) * g.color[ch];
  if (sh_degree > 0) {  // degree 0 (the paper's RGB colour) needs no view direction
    std::array<Lane<T, L>, 3> d;
    for (int k = 0; k < 3; ++k) d[k] = g.position[k] - camera.centre[k];
    const Lane<T, L> norm2 = d[0].square() + d[1].square() + d[2].square();
    const Lane<T, L> inv_norm = (norm2 > T(0)).select(norm2.sqrt().inverse(), T(0));
    std::array<Lane<T, L>, kMaxShBasis> y;
    ShBasis(sh_degree, Lane<T, L>(d[0] * inv_norm), Lane<T, L>(d[1] * inv_norm),
            Lane<T, L>(d[2] * inv_norm), &y);
    const int num_rest = ShRestCoefficients(sh_degree);
    for (int k = 0; k < num_rest; ++k) {
      for (int ch = 0; ch < 3; ++ch) rgb[ch] += y[k + 1] * g.sh_rest[3 * k + ch];
    }
  }
  for (int ch = 0; ch < 3; ++ch) rgb[ch] = rgb[ch].max(T(0));
  return rgb;
}

// Whether each lane is culled for certain, from the mean and the largest scale alone (no
// covariance): behind the near plane or beyond the far one (the projection's own tests), or
// its box outside the image with a radius bound. With s the largest scale, Σ₂_xx =
// ‖(J W R S)_0‖² + dilation ≤ (fx s / z)² (1 + clamp_x²) + dilation (W, R orthonormal, the
// clamped ray |x'/z| ≤ clamp_x), the same for y, and both extents (3.33 √Σ₂_xx, or
// 3 √λ_max with λ_max ≤ Σ₂_xx + Σ₂_yy + 0.32 under 3DGS's 0.1 floor) are at most
// 3.33 √(Σ₂_xx + Σ₂_yy + 0.32); inflated by 1 % and 2 px against rounding and the ceil.
template <typename T, int L>
LaneMask<L> CulledForSureLanes(const ProjectionCamera<T>& camera, const ProjectionOptions& options,
                               const std::array<Lane<T, L>, 3>& position,
                               const std::array<Lane<T, L>, 3>& log_scale) {
  const std::array<Lane<T, L>, 3> c = CameraPointLanes(camera, position);
  const Lane<T, L> rz = c[2].inverse();
  const Lane<T, L> s = log_scale[0].max(log_scale[1]).max(log_scale[2]).exp() * rz;
  const Lane<T, L> s2 = s.square();
  const Lane<T, L> var_x = camera.fx * camera.fx * (T(1) + camera.clamp_x * camera.clamp_x) * s2;
  const Lane<T, L> var_y = camera.fy * camera.fy * (T(1) + camera.clamp_y * camera.clamp_y) * s2;
  const Lane<T, L> r =
      T(1.01) * T(3.33) * (var_x + var_y + T(2) * T(options.dilation) + T(0.32)).sqrt() + T(2);
  const Lane<T, L> u = camera.fx * c[0] * rz + camera.cx;
  const Lane<T, L> v = camera.fy * c[1] * rz + camera.cy;
  const LaneMask<L> in_depth = c[2] > T(options.near_plane) && c[2] <= T(options.far_plane);
  const LaneMask<L> box_outside =
      u + r < T(0) || u - r > T(camera.width - 1) || v + r < T(0) || v - r > T(camera.height - 1);
  return !in_depth || box_outside;
}

template <typename T, int L>
void ProjectLanes(const ProjectionCamera<T>& camera, const ProjectionOptions& options,
                  int sh_degree, const GaussianLanes<T, L>& g, ProjectedLanes<T, L>* out) {
  const std::array<Lane<T, L>, 3> c = CameraPointLanes(camera, g.position);
  // s = exp ŝ and o = 1 / (1 + e^−ô), vectorized over the lanes.
  const std::array<Lane<T, L>, 3> scale = {g.log_scale[0].exp(), g.log_scale[1].exp(),
                                           g.log_scale[2].exp()};
  out->opacity = (T(1) + (-g.opacity_logit).exp()).inverse();
  const std::array<Lane<T, L>, 3> cov2d =
      Covariance2DLanes(camera, c, RotationLanes(g.rotation), scale, T(options.dilation));
  const Lane<T, L> det = cov2d[0] * cov2d[2] - cov2d[1].square();
  const Lane<T, L> inv_det = det.inverse();
  out->conic = {cov2d[2] * inv_det, -cov2d[1] * inv_det, cov2d[0] * inv_det};

  const Lane<T, L> rz = c[2].inverse();
  out->mean2d = {camera.fx * c[0] * rz + camera.cx, camera.fy * c[1] * rz + camera.cy};
  out->depth = c[2];
  // Bounded so that the conversion to int is defined; far larger than any image.
  constexpr T kMaxRadius = T(1 << 24);
  const std::array<Lane<T, L>, 2> extent = ExtentLanes(cov2d, out->opacity, options);
  out->radius = {extent[0].ceil().min(kMaxRadius), extent[1].ceil().min(kMaxRadius)};

  // Every comparison is false for NaN, which culls it.
  const T inf = std::numeric_limits<T>::infinity();
  out->visible = c[2] > T(options.near_plane) && c[2] <= T(options.far_plane) &&
                 out->opacity >= T(options.min_alpha) && det > T(0) && det < inf &&
                 out->radius[0] >= T(1) && out->radius[1] >= T(1) &&
                 // The box (u ± r_x, v ± r_y) contains a pixel centre of the image.
                 out->mean2d[0] + out->radius[0] >= T(0) &&
                 out->mean2d[0] - out->radius[0] <= T(camera.width - 1) &&
                 out->mean2d[1] + out->radius[1] >= T(0) &&
                 out->mean2d[1] - out->radius[1] <= T(camera.height - 1);
  if (out->visible.any()) out->rgb = ColorLanes(camera, sh_degree, g);
}

// ---------------------------------------------------------------------------------------
// The VJP on L Gaussians at once, for SH degree 0 (RGB colour: the mapper's and `mgso
// train`'s default; higher degrees run ProjectGaussianVjp row by row). The chain of
// ProjectGaussianVjp written out entry by entry, symmetric matrices as their six unique
// entries (xx, xy, xz, yy, yz, zz) and the zeros of J skipped; equal to it up to float
// rounding (tested against the double kernel). The conic and opacity are the forward
// pass's own (ProjectedGaussians), not recomputed.

template <typename T, int L>
struct ProjectedGradLanes {
  std::array<Lane<T, L>, 2> mean2d;
  std::array<Lane<T, L>, 3> conic;
  Lane<T, L> opacity;
  std::array<Lane<T, L>, 3> rgb;
  Lane<T, L> depth;
};

// Index of entry (i, j) of a symmetric 3×3 among (xx, xy, xz, yy, yz, zz).
constexpr int Sym3(int i, int j) {
  if (i > j) std::swap(i, j);
  return i == 0 ? j : (i == 1 ? 2 + j : 5);
}

template <typename T, int L>
using Sym3Lanes = std::array<Lane<T, L>, 6>;

// W A Wᵀ of a symmetric A (W the camera rotation); with W transposed, Wᵀ A W.
template <typename T, int L>
Sym3Lanes<T, L> RotateSym3(const Mat3<T>& w, const Sym3Lanes<T, L>& a, bool transposed) {
  const auto wv = [&](int i, int j) { return transposed ? w(j, i) : w(i, j); };
  std::array<Lane<T, L>, 9> wa;  // (W A)_ik
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      wa[3 * i + k] =
          wv(i, 0) * a[Sym3(0, k)] + wv(i, 1) * a[Sym3(1, k)] + wv(i, 2) * a[Sym3(2, k)];
    }
  }
  Sym3Lanes<T, L> out;
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) {
      out[Sym3(i, j)] = wa[3 * i] * wv(j, 0) + wa[3 * i + 1] * wv(j, 1) + wa[3 * i + 2] * wv(j, 2);
    }
  }
  return out;
}

template <typename T, int L>
// Writes the position, log-scale, rotation, opacity logit and colour lanes of *out (not
// sh_rest: degree 0). `forward` holds the forward pass's conic and opacity of the lanes.
void ProjectLanesVjp(const ProjectionCamera<T>& camera, const GaussianLanes<T, L>& g,
                     const ProjectedLanes<T, L>& forward, const ProjectedGradLanes<T, L>& v,
                     GaussianLanes<T, L>* out) {
  using A = Lane<T, L>;
  // ô ← o, and f_dc ← rgb = max(0, 0.5 + C0 f_dc).
  const A& opacity = forward.opacity;
  out->opacity_logit = opacity * (T(1) - opacity) * v.opacity;
  for (int ch = 0; ch < 3; ++ch) {
    out->color[ch] =
        (T(0.5) + T(kShC0) * g.color[ch] < T(0)).select(A::Zero(), T(kShC0) * v.rgb[ch]);
  }

  // Forward intermediates: q̄, R, s, M = R S, Σ = M Mᵀ, c, Σ_c = W Σ Wᵀ, J.
  const A inv_norm = InverseNormLanes(g.rotation);
  const std::array<A, 4> q = {g.rotation[0] * inv_norm, g.rotation[1] * inv_norm,
                              g.rotation[2] * inv_norm, g.rotation[3] * inv_norm};
  const std::array<A, 9> r = UnitRotationLanes<T, L>(q);
  const std::array<A, 3> scale = {g.log_scale[0].exp(), g.log_scale[1].exp(), g.log_scale[2].exp()};
  std::array<A, 9> m;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) m[3 * i + k] = r[3 * i + k] * scale[k];
  }
  Sym3Lanes<T, L> cov;
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) {
      cov[Sym3(i, j)] =
          m[3 * i] * m[3 * j] + m[3 * i + 1] * m[3 * j + 1] + m[3 * i + 2] * m[3 * j + 2];
    }
  }
  const Sym3Lanes<T, L> cov_cam = RotateSym3(camera.rotation, cov, /*transposed=*/false);
  const std::array<A, 3> c = CameraPointLanes(camera, g.position);
  const A rz = c[2].inverse();
  const A rz2 = rz * rz;
  const A rz3 = rz2 * rz;
  const A ratio_x = c[0] * rz, ratio_y = c[1] * rz;
  const auto clamped_x = ratio_x < -camera.clamp_x || ratio_x > camera.clamp_x;
  const auto clamped_y = ratio_y < -camera.clamp_y || ratio_y > camera.clamp_y;
  const A x_ray = c[2] * ratio_x.max(-camera.clamp_x).min(camera.clamp_x);
  const A y_ray = c[2] * ratio_y.max(-camera.clamp_y).min(camera.clamp_y);
  const T fx = camera.fx, fy = camera.fy;
  // J = [[j00, 0, j02], [0, j11, j12]].
  const A j00 = fx * rz, j11 = fy * rz;
  const A j02 = -fx * x_ray * rz2, j12 = -fy * y_ray * rz2;
  const A &qa = forward.conic[0], &qb = forward.conic[1], &qc = forward.conic[2];

  // Σ₂ ← conic: V = −Q Ĝ Q, Ĝ = [[g_A, g_B/2], [g_B/2, g_C]] (CovarianceToConicVjp).
  const A half_gb = T(0.5) * v.conic[1];
  const A t00 = qa * v.conic[0] + qb * half_gb, t01 = qa * half_gb + qb * v.conic[2];
  const A t10 = qb * v.conic[0] + qc * half_gb, t11 = qb * half_gb + qc * v.conic[2];
  const A v00 = -(t00 * qa + t01 * qb);
  const A v01 = -(t00 * qb + t01 * qc);
  const A v11 = -(t10 * qb + t11 * qc);

  // c, Σ_c ← (u, v), Σ₂ (PerspectiveProjectVjp): ∂L/∂Σ_c = Jᵀ V J, ∂L/∂J = 2 V J Σ_c.
  const A vj00 = v00 * j00, vj01 = v01 * j11, vj02 = v00 * j02 + v01 * j12;
  const A vj10 = v01 * j00, vj11 = v11 * j11, vj12 = v01 * j02 + v11 * j12;
  Sym3Lanes<T, L> v_cov_cam;
  v_cov_cam[Sym3(0, 0)] = j00 * vj00;
  v_cov_cam[Sym3(0, 1)] = j00 * vj01;
  v_cov_cam[Sym3(0, 2)] = j00 * vj02;
  v_cov_cam[Sym3(1, 1)] = j11 * vj11;
  v_cov_cam[Sym3(1, 2)] = j11 * vj12;
  v_cov_cam[Sym3(2, 2)] = j02 * vj02 + j12 * vj12;
  const auto vjc = [&](const A& a0, const A& a1, const A& a2, int k) {
    return T(2) * (a0 * cov_cam[Sym3(0, k)] + a1 * cov_cam[Sym3(1, k)] + a2 * cov_cam[Sym3(2, k)]);
  };
  const A v_j00 = vjc(vj00, vj01, vj02, 0), v_j02 = vjc(vj00, vj01, vj02, 2);
  const A v_j11 = vjc(vj10, vj11, vj12, 1), v_j12 = vjc(vj10, vj11, vj12, 2);
  const A& gu = v.mean2d[0];
  const A& gv = v.mean2d[1];
  std::array<A, 3> v_p;
  v_p[0] = fx * rz * gu + clamped_x.select(A::Zero(), -fx * rz2 * v_j02);
  v_p[1] = fy * rz * gv + clamped_y.select(A::Zero(), -fy * rz2 * v_j12);
  v_p[2] = -(fx * c[0] * gu + fy * c[1] * gv) * rz2 - fx * rz2 * v_j00 - fy * rz2 * v_j11 +
           clamped_x.select(fx * x_ray * rz3 * v_j02, T(2) * fx * c[0] * rz3 * v_j02) +
           clamped_y.select(fy * y_ray * rz3 * v_j12, T(2) * fy * c[1] * rz3 * v_j12) + v.depth;
  // μ ← c: Wᵀ ∂L/∂c.
  const Mat3<T>& w = camera.rotation;
  for (int k = 0; k < 3; ++k)
    out->position[k] = w(0, k) * v_p[0] + w(1, k) * v_p[1] + w(2, k) * v_p[2];

  // Σ ← Σ_c: Wᵀ V_c W; then q, ŝ ← Σ (QuatScaleToCovarianceVjp): ∂L/∂M = 2 V M,
  // ∂L/∂R = ∂L/∂M S, ∂L/∂s_k = Σ_i R_ik (∂L/∂M)_ik.
  const Sym3Lanes<T, L> v_cov = RotateSym3(w, v_cov_cam, /*transposed=*/true);
  std::array<A, 9> v_r;
  std::array<A, 3> v_s = {A::Zero(), A::Zero(), A::Zero()};
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      const A v_m = T(2) * (v_cov[Sym3(i, 0)] * m[k] + v_cov[Sym3(i, 1)] * m[3 + k] +
                            v_cov[Sym3(i, 2)] * m[6 + k]);
      v_r[3 * i + k] = v_m * scale[k];
      v_s[k] += r[3 * i + k] * v_m;
    }
  }
  for (int k = 0; k < 3; ++k) out->log_scale[k] = scale[k] * v_s[k];
  // q̄ ← R (QuaternionToRotationVjp), then q ← q̄ (NormalizeQuaternionVjp).
  const auto vr = [&](int i, int j) -> const A& { return v_r[3 * i + j]; };
  const A &qw = q[0], &qx = q[1], &qy = q[2], &qz = q[3];
  std::array<A, 4> v_q;
  v_q[0] =
      T(2) * (qx * (vr(2, 1) - vr(1, 2)) + qy * (vr(0, 2) - vr(2, 0)) + qz * (vr(1, 0) - vr(0, 1)));
  v_q[1] = T(2) * (T(-2) * qx * (vr(1, 1) + vr(2, 2)) + qy * (vr(0, 1) + vr(1, 0)) +
                   qz * (vr(0, 2) + vr(2, 0)) + qw * (vr(2, 1) - vr(1, 2)));
  v_q[2] = T(2) * (qx * (vr(0, 1) + vr(1, 0)) - T(2) * qy * (vr(0, 0) + vr(2, 2)) +
                   qz * (vr(1, 2) + vr(2, 1)) + qw * (vr(0, 2) - vr(2, 0)));
  v_q[3] = T(2) * (qx * (vr(0, 2) + vr(2, 0)) + qy * (vr(1, 2) + vr(2, 1)) -
                   T(2) * qz * (vr(0, 0) + vr(1, 1)) + qw * (vr(1, 0) - vr(0, 1)));
  const A dot = v_q[0] * q[0] + v_q[1] * q[1] + v_q[2] * q[2] + v_q[3] * q[3];
  for (int k = 0; k < 4; ++k) out->rotation[k] = (v_q[k] - dot * q[k]) * inv_norm;
}

}  // namespace

template <typename T>
bool ProjectGaussian(const ProjectionCamera<T>& camera, const ProjectionOptions& options,
                     int sh_degree, const GaussianParams<T>& params, ProjectedGaussian<T>* out) {
  GaussianLanes<T, 1> g;
  for (int k = 0; k < 3; ++k) {
    g.position[k] = params.position[k];
    g.log_scale[k] = params.log_scale[k];
    g.color[k] = params.color[k];
  }
  for (int k = 0; k < 4; ++k) g.rotation[k] = params.rotation[k];
  g.opacity_logit = params.opacity_logit;
  for (int k = 0; k < 3 * ShRestCoefficients(sh_degree); ++k) g.sh_rest[k] = params.sh_rest[k];
  ProjectedLanes<T, 1> p;
  ProjectLanes(camera, options, sh_degree, g, &p);
  if (!p.visible[0]) return false;
  out->mean2d = {p.mean2d[0][0], p.mean2d[1][0]};
  out->conic = {p.conic[0][0], p.conic[1][0], p.conic[2][0]};
  out->opacity = p.opacity[0];
  out->rgb = {p.rgb[0][0], p.rgb[1][0], p.rgb[2][0]};
  out->depth = p.depth[0];
  out->radius = {static_cast<int>(p.radius[0][0]), static_cast<int>(p.radius[1][0])};
  return true;
}

template <typename T>
bool CulledForSure(const ProjectionCamera<T>& camera, const ProjectionOptions& options,
                   const Vec3<T>& position, const Vec3<T>& log_scale) {
  std::array<Lane<T, 1>, 3> p, ls;
  for (int k = 0; k < 3; ++k) {
    p[k] = position[k];
    ls[k] = log_scale[k];
  }
  return CulledForSureLanes(camera, options, p, ls)[0];
}

// The chain, output to input (each step's derivation is at its VJP):
//   ô ← o:        ∂L/∂ô = o(1 − o) ∂L/∂o
//   SH ← rgb:     ∂L/∂f_dc, ∂L/∂sh_rest, and ∂L/∂μ through the view direction
//   Σ₂ ← conic:   CovarianceToConicVjp (the dilation is a constant: no effect)
//   c, Σ_c ← (u, v), Σ₂:  PerspectiveProjectVjp; ∂L/∂z += ∂L/∂depth
//   μ ← c:        ∂L/∂μ += Wᵀ ∂L/∂c
//   Σ ← Σ_c:      CovarianceToCameraVjp
//   q, ŝ ← Σ:     QuatScaleToCovarianceVjp
template <typename T>
void ProjectGaussianVjp(const ProjectionCamera<T>& camera, const ProjectionOptions& options,
                        int sh_degree, const GaussianParams<T>& params,
                        const ProjectedGaussianGrad<T>& grad, GaussianParamsGrad<T>* out) {
  // Forward intermediates, recomputed.
  const Vec3<T> p_cam = camera.rotation * params.position + camera.translation;
  const T opacity = Sigmoid(params.opacity_logit);
  const Mat3<T> covariance = QuatScaleToCovariance(params.rotation, params.log_scale);
  const Mat3<T> covariance_cam = CovarianceToCamera(camera.rotation, covariance);
  const PerspectiveProjection<T> projection = PerspectiveProject(camera, p_cam, covariance_cam);
  Vec3<T> conic;
  if (!CovarianceToConic(Dilated(projection.covariance2d, T(options.dilation)), &conic)) {
    conic.setZero();  // culled in the forward pass: no gradient through the conic
  }

  out->opacity_logit = opacity * (T(1) - opacity) * grad.opacity;

  out->color.setZero();
  const int num_rest = 3 * ShRestCoefficients(sh_degree);
  std::fill_n(out->sh_rest.begin(), num_rest, T(0));
  const Vec3<T> dir =
      sh_degree > 0 ? ViewDirection(params.position, camera.centre) : Vec3<T>(Vec3<T>::Zero());
  const Vec3<T> v_dir = ShColorVjp(sh_degree, dir, params.color.data(), params.sh_rest, grad.rgb,
                                   out->color.data(), out->sh_rest.data());
  const Vec3<T> v_position = sh_degree > 0 ? ViewDirectionVjp(params.position, camera.centre, v_dir)
                                           : Vec3<T>(Vec3<T>::Zero());

  const Mat2<T> v_covariance2d = CovarianceToConicVjp(conic, grad.conic);
  Vec3<T> v_p_cam;
  Mat3<T> v_covariance_cam;
  PerspectiveProjectVjp(camera, p_cam, covariance_cam, grad.mean2d, v_covariance2d, &v_p_cam,
                        &v_covariance_cam);
  v_p_cam[2] += grad.depth;
  out->position = v_position + camera.rotation.transpose() * v_p_cam;
  QuatScaleToCovarianceVjp(params.rotation, params.log_scale,
                           CovarianceToCameraVjp(camera.rotation, v_covariance_cam), &out->rotation,
                           &out->log_scale);
}

// ---------------------------------------------------------------------------------------
// The whole map.

namespace {

constexpr int kRowsPerTask = 2048;

void CheckShapes(const Gaussians& g, const char* what) {
  MGSO_CHECK(g.sh_degree >= 0 && g.sh_degree <= kMaxShDegree,
             what << ": SH degree " << g.sh_degree << " is not in 0..3");
  const auto n = static_cast<std::size_t>(g.size());
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    MGSO_CHECK(g.Data(param).size() == n * static_cast<std::size_t>(g.Dims(param)),
               what << ": parameter " << p << " has " << g.Data(param).size() << " values for " << n
                    << " rows");
  }
}

GaussianParams<float> RowParams(const Gaussians& g, std::size_t i) {
  const auto rest = static_cast<std::size_t>(3 * ShRestCoefficients(g.sh_degree));
  GaussianParams<float> p;
  p.position = Eigen::Map<const Vec3f>(g.position.data() + 3 * i);
  p.log_scale = Eigen::Map<const Vec3f>(g.log_scale.data() + 3 * i);
  p.rotation = Eigen::Map<const Vec4f>(g.rotation.data() + 4 * i);
  p.opacity_logit = g.opacity_logit[i];
  p.color = Eigen::Map<const Vec3f>(g.color.data() + 3 * i);
  p.sh_rest = rest > 0 ? g.sh_rest.data() + rest * i : nullptr;
  return p;
}

constexpr int kProjectionLanes = 16;  // Gaussians per SIMD block (one AVX-512 register of floats)

// Rows [begin, begin + count) of the map into lanes, count ≤ kProjectionLanes; the lanes past count
// repeat row `begin` so that they hold valid values (their results are dropped).
template <int kDims>
void GatherRows(const float* rows /*[N, kDims]*/, int begin, int count,
                Lane<float, kProjectionLanes>* lanes /*[kDims]*/) {
  // (A one-column block must be column-major for Eigen; it is the same memory.)
  using Block =
      Eigen::Array<float, kProjectionLanes, kDims, kDims == 1 ? Eigen::ColMajor : Eigen::RowMajor>;
  if (count == kProjectionLanes) {  // a transpose of the [kProjectionLanes, kDims] block
    const Eigen::Map<const Block> block(rows + static_cast<std::ptrdiff_t>(kDims) * begin);
    for (int k = 0; k < kDims; ++k) lanes[k] = block.col(k);
    return;
  }
  for (int l = 0; l < kProjectionLanes; ++l) {
    const std::ptrdiff_t i = begin + (l < count ? l : 0);
    for (int k = 0; k < kDims; ++k) lanes[k][l] = rows[kDims * i + k];
  }
}

// The inputs of CulledForSureLanes: mean and log-scale.
void GatherCullLanes(const Gaussians& g, int begin, int count,
                     GaussianLanes<float, kProjectionLanes>* lanes) {
  GatherRows<3>(g.position.data(), begin, count, lanes->position.data());
  GatherRows<3>(g.log_scale.data(), begin, count, lanes->log_scale.data());
}

// The other parameters.
void GatherRestLanes(const Gaussians& g, int begin, int count,
                     GaussianLanes<float, kProjectionLanes>* lanes) {
  GatherRows<4>(g.rotation.data(), begin, count, lanes->rotation.data());
  GatherRows<3>(g.color.data(), begin, count, lanes->color.data());
  GatherRows<1>(g.opacity_logit.data(), begin, count, &lanes->opacity_logit);
  // sh_rest rows have 3K = 9, 24 or 45 values.
  const float* sh_rest = g.sh_rest.data();
  switch (g.sh_degree) {
    case 1:
      GatherRows<9>(sh_rest, begin, count, lanes->sh_rest.data());
      break;
    case 2:
      GatherRows<24>(sh_rest, begin, count, lanes->sh_rest.data());
      break;
    case 3:
      GatherRows<45>(sh_rest, begin, count, lanes->sh_rest.data());
      break;
    default:
      break;
  }
}

void GatherLanes(const Gaussians& g, int begin, int count,
                 GaussianLanes<float, kProjectionLanes>* lanes) {
  GatherCullLanes(g, begin, count, lanes);
  GatherRestLanes(g, begin, count, lanes);
}

// Rows begin.. as ScatterLanes writes culled rows: zeros.
void ZeroRows(int begin, int count, ProjectedGaussians* out) {
  const auto b = static_cast<std::ptrdiff_t>(begin);
  std::fill_n(out->mean2d.begin() + 2 * b, 2 * count, 0.0f);
  std::fill_n(out->conic.begin() + 3 * b, 3 * count, 0.0f);
  std::fill_n(out->rgb.begin() + 3 * b, 3 * count, 0.0f);
  std::fill_n(out->opacity.begin() + b, count, 0.0f);
  std::fill_n(out->depth.begin() + b, count, 0.0f);
  std::fill_n(out->radius.begin() + 2 * b, 2 * count, 0);
}

// The first `count` lanes into rows begin.. of *out; culled rows get zeros.
void ScatterLanes(const ProjectedLanes<float, kProjectionLanes>& p, int begin, int count,
                  ProjectedGaussians* out) {
  for (int l = 0; l < count; ++l) {
    const auto i = static_cast<std::size_t>(begin + l);
    const bool visible = p.visible[l];
    const auto value = [visible, l](const Lane<float, kProjectionLanes>& lane) {
      return visible ? lane[l] : 0.0f;
    };
    for (std::size_t k = 0; k < 2; ++k) out->mean2d[2 * i + k] = value(p.mean2d[k]);
    for (std::size_t k = 0; k < 3; ++k) {
      out->conic[3 * i + k] = value(p.conic[k]);
      out->rgb[3 * i + k] = value(p.rgb[k]);
    }
    out->opacity[i] = value(p.opacity);
    out->depth[i] = value(p.depth);
    for (std::size_t k = 0; k < 2; ++k) {
      out->radius[2 * i + k] = static_cast<std::int32_t>(value(p.radius[k]));
    }
  }
}

ProjectedGaussianGrad<float> RowGrad(const ProjectedGradients& g, std::size_t i) {
  ProjectedGaussianGrad<float> r;
  r.mean2d = Eigen::Map<const Vec2f>(g.mean2d.data() + 2 * i);
  r.conic = Eigen::Map<const Vec3f>(g.conic.data() + 3 * i);
  r.opacity = g.opacity[i];
  r.rgb = Eigen::Map<const Vec3f>(g.rgb.data() + 3 * i);
  r.depth = g.depth.empty() ? 0.0f : g.depth[i];
  return r;
}

void AddRowGrad(const GaussianParamsGrad<float>& v, std::size_t i, Gaussians* grads) {
  Eigen::Map<Vec3f>(grads->position.data() + 3 * i) += v.position;
  Eigen::Map<Vec3f>(grads->log_scale.data() + 3 * i) += v.log_scale;
  Eigen::Map<Vec4f>(grads->rotation.data() + 4 * i) += v.rotation;
  grads->opacity_logit[i] += v.opacity_logit;
  Eigen::Map<Vec3f>(grads->color.data() + 3 * i) += v.color;
  const auto rest = static_cast<std::size_t>(3 * ShRestCoefficients(grads->sh_degree));
  float* sh_rest = grads->sh_rest.data() + rest * i;
  for (std::size_t k = 0; k < rest; ++k) sh_rest[k] += v.sh_rest[k];
}

// The forward pass's conic and opacity, as the VJP reads them.
void GatherForwardLanes(const ProjectedGaussians& projected, int begin, int count,
                        ProjectedLanes<float, kProjectionLanes>* lanes) {
  GatherRows<3>(projected.conic.data(), begin, count, lanes->conic.data());
  GatherRows<1>(projected.opacity.data(), begin, count, &lanes->opacity);
}

void GatherGradLanes(const ProjectedGradients& grads, int begin, int count,
                     ProjectedGradLanes<float, kProjectionLanes>* lanes) {
  GatherRows<2>(grads.mean2d.data(), begin, count, lanes->mean2d.data());
  GatherRows<3>(grads.conic.data(), begin, count, lanes->conic.data());
  GatherRows<1>(grads.opacity.data(), begin, count, &lanes->opacity);
  GatherRows<3>(grads.rgb.data(), begin, count, lanes->rgb.data());
  if (grads.depth.empty()) {
    lanes->depth.setZero();
  } else {
    GatherRows<1>(grads.depth.data(), begin, count, &lanes->depth);
  }
}

// Adds the first `count` lanes to rows begin.. of *grads, skipping the rows the forward pass
// culled (radius (0, 0)).
void AddGradLanes(const GaussianLanes<float, kProjectionLanes>& v,
                  const ProjectedGaussians& projected, int begin, int count, Gaussians* grads) {
  for (int l = 0; l < count; ++l) {
    const auto i = static_cast<std::size_t>(begin + l);
    if (projected.radius[2 * i] == 0 && projected.radius[2 * i + 1] == 0) continue;
    for (std::size_t k = 0; k < 3; ++k) {
      grads->position[3 * i + k] += v.position[k][l];
      grads->log_scale[3 * i + k] += v.log_scale[k][l];
      grads->color[3 * i + k] += v.color[k][l];
    }
    for (std::size_t k = 0; k < 4; ++k) grads->rotation[4 * i + k] += v.rotation[k][l];
    grads->opacity_logit[i] += v.opacity_logit[l];
  }
}

// fn(begin, end) over [0, n), on the pool if there is one.
template <typename F>
void ForRows(int n, ThreadPool* pool, const F& fn) {
  if (pool != nullptr && pool->num_threads() > 1 && n > kRowsPerTask) {
    pool->ParallelFor(0, n, kRowsPerTask, fn);
  } else if (n > 0) {
    fn(0, n);
  }
}

}  // namespace

void ProjectGaussians(const Gaussians& gaussians, const View& view,
                      const ProjectionOptions& options, ProjectedGaussians* out, ThreadPool* pool) {
  MGSO_CHECK(out != nullptr, "no output");
  CheckShapes(gaussians, "map");
  const int n = gaussians.size();
  out->Resize(n);
  out->width = view.camera.width;
  out->height = view.camera.height;
  const ProjectionCamera<float> camera = MakeProjectionCamera<float>(view, options);
  const int sh_degree = gaussians.sh_degree;
  ForRows(n, pool, [&](int begin, int end) {
    GaussianLanes<float, kProjectionLanes> lanes;
    ProjectedLanes<float, kProjectionLanes> projected;
    for (int block = begin; block < end; block += kProjectionLanes) {
      const int count = std::min(kProjectionLanes, end - block);
      // Rows seeded together lie together, so whole blocks are often outside the view; the
      // mean and scale tell for certain at a fraction of the projection's cost.
      GatherCullLanes(gaussians, block, count, &lanes);
      if (CulledForSureLanes(camera, options, lanes.position, lanes.log_scale).all()) {
        ZeroRows(block, count, out);
        continue;
      }
      GatherRestLanes(gaussians, block, count, &lanes);
      ProjectLanes(camera, options, sh_degree, lanes, &projected);
      ScatterLanes(projected, block, count, out);
    }
  });
}

void ProjectGaussiansBackward(const Gaussians& gaussians, const View& view,
                              const ProjectionOptions& options, const ProjectedGaussians& projected,
                              const ProjectedGradients& grads, Gaussians* param_grads,
                              ThreadPool* pool) {
  MGSO_CHECK(param_grads != nullptr, "no output");
  CheckShapes(gaussians, "map");
  CheckShapes(*param_grads, "gradients");
  const int n = gaussians.size();
  const auto size = static_cast<std::size_t>(n);
  MGSO_CHECK(param_grads->size() == n && param_grads->sh_degree == gaussians.sh_degree,
             "gradients are shaped " << param_grads->size() << " × degree "
                                     << param_grads->sh_degree << ", the map " << n << " × degree "
                                     << gaussians.sh_degree);
  MGSO_CHECK(projected.size() == n && projected.radius.size() == 2 * size,
             "projection has " << projected.size() << " rows for " << n << " Gaussians");
  MGSO_CHECK(grads.mean2d.size() == 2 * size && grads.conic.size() == 3 * size &&
                 grads.opacity.size() == size && grads.rgb.size() == 3 * size &&
                 (grads.depth.empty() || grads.depth.size() == size),
             "projected gradients are not shaped for " << n << " Gaussians");
  const ProjectionCamera<float> camera = MakeProjectionCamera<float>(view, options);
  const int sh_degree = gaussians.sh_degree;
  if (sh_degree == 0) {
    ForRows(n, pool, [&](int begin, int end) {
      GaussianLanes<float, kProjectionLanes> lanes;
      ProjectedLanes<float, kProjectionLanes> forward;
      ProjectedGradLanes<float, kProjectionLanes> grad_lanes;
      GaussianLanes<float, kProjectionLanes> v;
      for (int block = begin; block < end; block += kProjectionLanes) {
        const int count = std::min(kProjectionLanes, end - block);
        // Rows seeded together lie together, so whole blocks are often outside the view.
        if (std::all_of(projected.radius.begin() + 2 * block,
                        projected.radius.begin() + 2 * (block + count),
                        [](std::int32_t r) { return r == 0; })) {
          continue;
        }
        GatherLanes(gaussians, block, count, &lanes);
        GatherForwardLanes(projected, block, count, &forward);
        GatherGradLanes(grads, block, count, &grad_lanes);
        ProjectLanesVjp(camera, lanes, forward, grad_lanes, &v);
        AddGradLanes(v, projected, block, count, param_grads);
      }
    });
    return;
  }
  ForRows(n, pool, [&](int begin, int end) {
    GaussianParamsGrad<float> v;
    for (auto i = static_cast<std::size_t>(begin); i < static_cast<std::size_t>(end); ++i) {
      if (projected.radius[2 * i] == 0 && projected.radius[2 * i + 1] == 0) continue;
      ProjectGaussianVjp(camera, options, sh_degree, RowParams(gaussians, i), RowGrad(grads, i),
                         &v);
      AddRowGrad(v, i, param_grads);
    }
  });
}

// ---------------------------------------------------------------------------------------

#define MGSO_INSTANTIATE_PROJECTION(T)                                                             \
  template ProjectionCamera<T> MakeProjectionCamera<T>(const View&, const ProjectionOptions&);     \
  template Mat3<T> CovarianceToCamera<T>(const Mat3<T>&, const Mat3<T>&);                          \
  template Mat3<T> CovarianceToCameraVjp<T>(const Mat3<T>&, const Mat3<T>&);                       \
  template PerspectiveProjection<T> PerspectiveProject<T>(const ProjectionCamera<T>&,              \
                                                          const Vec3<T>&, const Mat3<T>&);         \
  template void PerspectiveProjectVjp<T>(const ProjectionCamera<T>&, const Vec3<T>&,               \
                                         const Mat3<T>&, const Vec2<T>&, const Mat2<T>&, Vec3<T>*, \
                                         Mat3<T>*);                                                \
  template bool CovarianceToConic<T>(const Mat2<T>&, Vec3<T>*);                                    \
  template Mat2<T> CovarianceToConicVjp<T>(const Vec3<T>&, const Vec3<T>&);                        \
  template bool ProjectGaussian<T>(const ProjectionCamera<T>&, const ProjectionOptions&, int,      \
                                   const GaussianParams<T>&, ProjectedGaussian<T>*);               \
  template bool CulledForSure<T>(const ProjectionCamera<T>&, const ProjectionOptions&,             \
                                 const Vec3<T>&, const Vec3<T>&);                                  \
  template void ProjectGaussianVjp<T>(const ProjectionCamera<T>&, const ProjectionOptions&, int,   \
                                      const GaussianParams<T>&, const ProjectedGaussianGrad<T>&,   \
                                      GaussianParamsGrad<T>*);

MGSO_INSTANTIATE_PROJECTION(float)
MGSO_INSTANTIATE_PROJECTION(double)
#undef MGSO_INSTANTIATE_PROJECTION

}  // namespace mgso::splat
