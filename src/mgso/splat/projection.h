#pragma once
#include <string_view>
// The projection stage of the splatting engine: each Gaussian of the map to the screen
// (EWA splatting, reference/gaussian_splatting.md §1), and the hand-written VJP back to the
// map's parameters (§2 "From 2D to 3D").
//
// Forward, per Gaussian (c = W μ + t in camera coordinates, OpenCV axes):
//   cull z ≤ near or z > far, o = sigmoid(ô) < min_alpha
//   Σ  = R(q̄) S² R(q̄)ᵀ                                  (covariance.h)
//   Σ₂ = J W Σ Wᵀ Jᵀ + dilation·I,  J = ∂π/∂c at the ray clamped to ±fov_clamp·tan(fov/2)
//   cull det Σ₂ ≤ 0;  conic = Σ₂⁻¹
//   (u, v) = (fx x/z + cx, fy y/z + cy)                   (integer pixel centres, DSO's K)
//   rgb from SH (spherical_harmonics.h), depth = z, extent radius per axis
//   cull the box (u ± r_x, v ± r_y) if it contains no pixel centre of the image.
// Culled rows get radius (0, 0) and zeros elsewhere.
//
// The per-Gaussian maths is templated on the scalar so that the tests can run it in double
// against finite differences; the map-wide functions use float and a ThreadPool. Both passes
// run 16 Gaussians at a time in SIMD lanes (the backward pass recomputes the forward
// intermediates it needs; at SH degree > 0 it runs ProjectGaussianVjp one Gaussian at a
// time). Every row is independent, so the results do not depend on the thread count or the
// chunking.

#include <array>

#include "mgso/geometry/types.h"
#include "mgso/splat/gaussians.h"
#include "mgso/splat/projected.h"
#include "mgso/splat/view.h"
#include "mgso/util/thread_pool.h"

namespace mgso::splat {

struct ProjectionOptions {
  float near_plane = 0.01f;  // camera z at or below this is culled (gsplat; 3DGS uses 0.2)
  float far_plane = 1e10f;   // camera z above this is culled
  float dilation = 0.3f;     // low-pass filter added to Σ₂'s diagonal, px²
  // The EWA Jacobian is taken at the ray clamped to |x/z| ≤ fov_clamp·W/(2 fx) (and the same
  // for y), so that Gaussians far outside the view do not blow up. Symmetric about the
  // optical axis as in 3DGS (gsplat's limits follow cx, cy instead).
  float fov_clamp = 1.3f;
  // Extent per axis r = ⌈k √Σ₂_ii⌉ with k = min(3.33, √(2 ln(o / min_alpha))), where the
  // Gaussian's α falls below min_alpha (gsplat); otherwise 3DGS's ⌈3 √λ_max⌉ on both axes.
  bool opacity_aware_extent = true;
  // The rasterizer's α threshold (RasterOptions::min_alpha, keep them equal): Gaussians with
  // o below it can never contribute and are culled.
  float min_alpha = 1.0f / 255.0f;

  template <class V>
  void VisitFields(V&& v) {
    v("near_plane", near_plane);
    v("far_plane", far_plane);
    v("dilation", dilation);
    v("fov_clamp", fov_clamp);
    v("opacity_aware_extent", opacity_aware_extent);
    v("min_alpha", min_alpha);
  }
  // Throws InputError naming "splat.projection.<field>".
  // Errors name the options as `at` + field, their place in the configuration (default:
  // `mgso train`'s).
  void Validate(std::string_view at = "splat.render.projection.") const;
};

// Projects every Gaussian of the map into the view and fills every row of *out (resized to
// the map). Options must be valid. pool may be null (runs on the calling thread).
void ProjectGaussians(const Gaussians& gaussians, const View& view,
                      const ProjectionOptions& options, ProjectedGaussians* out,
                      ThreadPool* pool = nullptr);

// The VJP of ProjectGaussians: ADDS ∂L/∂ position, log_scale, rotation, opacity_logit, color
// and sh_rest to *param_grads (shaped like the map; the caller zeroes it) for every row that
// `projected` (this view's ProjectGaussians output) did not cull. grads.depth may be empty
// (no depth loss); grads.abs_mean2d is not read.
void ProjectGaussiansBackward(const Gaussians& gaussians, const View& view,
                              const ProjectionOptions& options, const ProjectedGaussians& projected,
                              const ProjectedGradients& grads, Gaussians* param_grads,
                              ThreadPool* pool = nullptr);

// ---------------------------------------------------------------------------------------
// Per-Gaussian maths (instantiated for float and double).

// What every Gaussian of one view shares.
template <typename T>
struct ProjectionCamera {
  Mat3<T> rotation;     // W of cam_from_world
  Vec3<T> translation;  // t of cam_from_world
  Vec3<T> centre;       // the camera centre in world coordinates, −Wᵀ t
  T fx, fy, cx, cy;
  T clamp_x, clamp_y;  // ray-clamp limits of x/z and y/z: fov_clamp · tan(fov/2)
  int width, height;
};

template <typename T>
ProjectionCamera<T> MakeProjectionCamera(const View& view, const ProjectionOptions& options);

// One Gaussian's parameters, as stored in the map.
template <typename T>
struct GaussianParams {
  Vec3<T> position;
  Vec3<T> log_scale;
  Vec4<T> rotation;  // raw (w, x, y, z)
  T opacity_logit;
  Vec3<T> color;     // f_dc
  const T* sh_rest;  // [3K] coefficient-major; null at degree 0
};

// ∂L/∂ of one Gaussian's parameters (sh_rest: the first 3K entries).
template <typename T>
struct GaussianParamsGrad {
  Vec3<T> position;
  Vec3<T> log_scale;
  Vec4<T> rotation;
  T opacity_logit;
  Vec3<T> color;
  std::array<T, 3 * ShRestCoefficients(3)> sh_rest;
};

// One row of ProjectedGaussians.
template <typename T>
struct ProjectedGaussian {
  Vec2<T> mean2d;
  Vec3<T> conic;  // (A, B, C)
  T opacity;
  Vec3<T> rgb;
  T depth;
  std::array<int, 2> radius;
};

// One row of ProjectedGradients (conic: the full ∂L/∂B convention of projected.h).
template <typename T>
struct ProjectedGaussianGrad {
  Vec2<T> mean2d;
  Vec3<T> conic;
  T opacity;
  Vec3<T> rgb;
  T depth;
};

// Projects one Gaussian; false if it is culled (*out is then unspecified). The same code as
// ProjectGaussians' SIMD loop, on one lane; Σ₂ comes from the fused factor J W R S rather than
// the stages below (equal up to rounding; the tests check both).
template <typename T>
bool ProjectGaussian(const ProjectionCamera<T>& camera, const ProjectionOptions& options,
                     int sh_degree, const GaussianParams<T>& params, ProjectedGaussian<T>* out);

// True only if ProjectGaussian certainly culls a Gaussian with this mean and log-scale,
// whatever its rotation and opacity (a cheap bound; ProjectGaussians skips blocks of 16
// Gaussians that are all culled for sure). False says nothing.
template <typename T>
bool CulledForSure(const ProjectionCamera<T>& camera, const ProjectionOptions& options,
                   const Vec3<T>& position, const Vec3<T>& log_scale);

// The VJP of ProjectGaussian's differentiable outputs (the radius has none) for a Gaussian it
// did not cull. Writes (does not add) *out.
template <typename T>
void ProjectGaussianVjp(const ProjectionCamera<T>& camera, const ProjectionOptions& options,
                        int sh_degree, const GaussianParams<T>& params,
                        const ProjectedGaussianGrad<T>& grad, GaussianParamsGrad<T>* out);

// The stages ProjectGaussian is made of, each paired with its VJP. Matrix gradients follow
// covariance.h: ∂L/∂A_ij with the entries treated as independent.

// Σ_c = W Σ Wᵀ, and its VJP ∂L/∂Σ = Wᵀ (∂L/∂Σ_c) W.
template <typename T>
Mat3<T> CovarianceToCamera(const Mat3<T>& rotation, const Mat3<T>& covariance);
template <typename T>
Mat3<T> CovarianceToCameraVjp(const Mat3<T>& rotation, const Mat3<T>& v_covariance_cam);

// The pinhole mean and the EWA covariance J Σ_c Jᵀ (without dilation) of a camera point.
template <typename T>
struct PerspectiveProjection {
  Vec2<T> mean2d;
  Mat2<T> covariance2d;
};
template <typename T>
PerspectiveProjection<T> PerspectiveProject(const ProjectionCamera<T>& camera, const Vec3<T>& p_cam,
                                            const Mat3<T>& covariance_cam);
// Writes ∂L/∂c and ∂L/∂Σ_c from ∂L/∂(u, v) and ∂L/∂Σ₂ (gsplat's persp_proj_vjp).
template <typename T>
void PerspectiveProjectVjp(const ProjectionCamera<T>& camera, const Vec3<T>& p_cam,
                           const Mat3<T>& covariance_cam, const Vec2<T>& v_mean2d,
                           const Mat2<T>& v_covariance2d, Vec3<T>* v_p_cam,
                           Mat3<T>* v_covariance_cam);

// conic (A, B, C) of Σ₂⁻¹ = [[A, B], [B, C]]; false unless det Σ₂ is positive and finite.
template <typename T>
bool CovarianceToConic(const Mat2<T>& covariance2d, Vec3<T>* conic);
// ∂L/∂Σ₂ from the conic and its gradient (full ∂L/∂B; gsplat's inverse_vjp).
template <typename T>
Mat2<T> CovarianceToConicVjp(const Vec3<T>& conic, const Vec3<T>& v_conic);

}  // namespace mgso::splat
