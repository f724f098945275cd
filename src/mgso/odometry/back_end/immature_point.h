#pragma once
// Candidate points with an inverse-depth interval (DSO's ImmaturePoint): a pixel selected in
// a keyframe whose depth is not known yet. Every later frame with a pose is searched along
// the epipolar line of the interval (TraceOn, DSO's traceOn), which narrows the interval;
// when the map needs points, a well-traced candidate is turned into an active point by a
// depth-only Gauss-Newton fit against the window's keyframes (OptimizeImmaturePoint, DSO's
// FullSystem::optimizeImmaturePoint).
//
// Geometry. With target_from_host = (R, t) and host pixel p = (u, v, 1), the point at inverse
// depth ρ lands at π(K R K⁻¹ p + K t ρ) in the target: as ρ runs over [ρ_min, ρ_max] the
// projection runs along a segment of the epipolar line, which the trace searches with the
// 8-pixel pattern. Host and target share one camera (level 0).
//
// Owned and used by one thread at a time (tracing a frame runs over the points in chunks).

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "mgso/camera/pinhole_camera.h"
#include "mgso/geometry/se3.h"
#include "mgso/odometry/front_end/frame.h"
#include "mgso/odometry/front_end/pixel_selector.h"
#include "mgso/odometry/photometric_residual.h"

namespace mgso::odometry {

// What the last trace found (DSO's ImmaturePointStatus).
enum class TraceStatus {
  kGood,           // matched; the interval is the match ± its error bound
  kOob,            // left the image, or too large a scale change; final (never traced again)
  kOutlier,        // the best match's energy is above the threshold (twice in a row: kOob)
  kSkipped,        // the interval projects to less than slack_interval pixels: nothing to gain
  kBadCondition,   // the error bound along the line exceeds half the segment (gradient ⟂ line)
  kUninitialized,  // never traced
};
const char* TraceStatusName(TraceStatus status);

struct TraceOptions {
  // Longest search, as a fraction of width + height (setting_maxPixSearch: ≈ 30 px at 640×480).
  float max_pixel_search = 0.027f;
  // Segments shorter than this (pixels) are not searched (setting_trace_slackInterval).
  float slack_interval = 1.5f;
  // A search must be able to shrink the interval by this factor, else kBadCondition
  // (setting_trace_minImprovementFactor).
  float min_improvement_factor = 2.0f;
  float step_size = 1.0f;  // pixels between search positions (setting_trace_stepsize)
  int max_steps = 99;      // DSO's error buffer holds 100 energies
  // Positions within this many steps of the best are not second best (quality ratio,
  // setting_minTraceTestRadius).
  int min_test_radius = 2;
  int gn_iterations = 3;      // setting_trace_GNIterations
  float gn_threshold = 0.1f;  // stop when the step along the line is below (pixels)
  float gn_max_step = 0.5f;   // per Gauss-Newton step (pixels)
  // The match is an outlier at energy ≥ this × the point's threshold
  // (setting_trace_extraSlackOnTH).
  float outlier_slack = 1.2f;
  // Projections closer than this to the image edge are out of bounds (DSO: u > 4, u < w − 5).
  int border = 4;
  // Allowed depth ratio target/host at the near end of the interval (DSO: 0.75–1.5).
  float min_scale_change = 0.75f;
  float max_scale_change = 1.5f;

  template <class V>
  void VisitFields(V&& v) {
    v("max_pixel_search", max_pixel_search);
    v("slack_interval", slack_interval);
    v("min_improvement_factor", min_improvement_factor);
    v("step_size", step_size);
    v("max_steps", max_steps);
    v("min_test_radius", min_test_radius);
    v("gn_iterations", gn_iterations);
    v("gn_threshold", gn_threshold);
    v("gn_max_step", gn_max_step);
    v("outlier_slack", outlier_slack);
    v("border", border);
    v("min_scale_change", min_scale_change);
    v("max_scale_change", max_scale_change);
  }
  // Throws InputError naming the option ("trace.*").
  void Validate() const;
};

// What tracing and activation need of one (host, target) pair, computed once per pair and
// frame (DSO's FrameFramePrecalc): level-0 geometry and the relative brightness.
struct HostToTarget {
  Eigen::Matrix3f krki;                  // K R K⁻¹
  Eigen::Vector3f kt;                    // K t
  Eigen::Matrix3f rki;                   // R K⁻¹: host pixel to target ray (per pattern pixel)
  Eigen::Vector3f t;                     // t
  float fx = 0, fy = 0, cx = 0, cy = 0;  // level-0 intrinsics
  float a = 1.0f;                        // a_ht (RelativeBrightness)
  float b = 0.0f;                        // b_ht

  // `relative_brightness` = (a_ht, b_ht) from RelativeBrightness.
  static HostToTarget Make(const SE3d& target_from_host, const PinholeCamera& camera,
                           const Vec2d& relative_brightness = Vec2d(1.0, 0.0));
};

namespace trace_internal {
struct TracePattern;  // TraceOn's rotated pattern (immature_point.cc)
}  // namespace trace_internal

class ImmaturePoint {
 public:
  // Reads the pattern at level 0 of the host around (pixel.x, pixel.y). A point whose
  // pattern does not lie inside the image (or reads a non-finite value) is not valid().
  ImmaturePoint(const FramePyramid& host, const SelectedPixel& pixel);

  // DSO's traceOn: searches `target` (level 0 is read) along the epipolar segment of the
  // interval and updates the interval, quality and status. No allocation.
  TraceStatus TraceOn(const FramePyramid& target, const HostToTarget& host_to_target,
                      const TraceOptions& options = {});

  bool valid() const { return valid_; }
  float u() const { return u_; }
  float v() const { return v_; }
  int type() const { return type_; }
  // Inverse depth interval; idepth_max is +∞ until the first successful trace.
  float idepth_min() const { return idepth_min_; }
  float idepth_max() const { return idepth_max_; }
  bool bounded() const { return std::isfinite(idepth_max_); }
  // Second-best / best energy of the discrete searches (how unique the match is); 1e4
  // before the first search.
  float quality() const { return quality_; }
  float energy_threshold() const { return energy_threshold_; }
  TraceStatus last_status() const { return last_status_; }
  // Where the last trace put the point (the segment's middle for kSkipped/kBadCondition;
  // (−1, −1) when it failed) and the length in pixels of the interval there (activation
  // requires < 8).
  const Eigen::Vector2f& last_trace_uv() const { return last_trace_uv_; }
  float last_trace_pixel_interval() const { return last_trace_pixel_interval_; }

  const std::array<float, kPatternSize>& color() const { return color_; }
  const std::array<float, kPatternSize>& weights() const { return weights_; }
  // Σ over the pattern of ∇I ∇Iᵀ (host): how well the pattern locates along a direction.
  const Eigen::Matrix2f& gradient_tensor() const { return gradient_tensor_; }

  // Sets the interval directly (tests; seeding from a known depth).
  void SetInterval(float idepth_min, float idepth_max) {
    idepth_min_ = idepth_min;
    idepth_max_ = idepth_max;
  }

 private:
  // TraceOn's steps (immature_point.cc).
  struct EpipolarSegment;
  // The segment of the interval in the target, or the status that ends the trace (out of
  // the image, an interval already short enough, no translation).
  std::optional<TraceStatus> ProjectInterval(const ImageGradF& image,
                                             const HostToTarget& host_to_target,
                                             const TraceOptions& options, EpipolarSegment* segment);
  // Pixels along the line within which a match locates the point (∞ for a pattern without
  // gradient along it).
  float MatchErrorBound(const Eigen::Vector2f& segment) const;
  // Gauss-Newton on the position along the line from the discrete match; its energy.
  float RefineAlongLine(const ImageGradF& image, const trace_internal::TracePattern& pattern,
                        float dx, float dy, const TraceOptions& options, float* best_u,
                        float* best_v, float best_energy) const;

  TraceStatus Fail(TraceStatus status) {
    last_trace_uv_ = Eigen::Vector2f(-1.0f, -1.0f);
    last_trace_pixel_interval_ = 0.0f;
    return last_status_ = status;
  }

  float u_ = 0.0f;
  float v_ = 0.0f;
  int type_ = 1;
  bool valid_ = false;
  std::array<float, kPatternSize> color_{};
  std::array<float, kPatternSize> weights_{};
  Eigen::Matrix2f gradient_tensor_ = Eigen::Matrix2f::Zero();
  float idepth_min_ = 0.0f;
  float idepth_max_ = std::numeric_limits<float>::infinity();
  float quality_ = 1e4f;
  float energy_threshold_ = kPatternOutlierEnergy;
  TraceStatus last_status_ = TraceStatus::kUninitialized;
  Eigen::Vector2f last_trace_uv_ = Eigen::Vector2f(-1.0f, -1.0f);
  float last_trace_pixel_interval_ = 0.0f;
};

// Activation (DSO's activatePointsMT conditions): a candidate may be activated when its last
// trace did not fail in the image (kGood, kSkipped, kBadCondition or kOob), its interval
// spanned less than max_pixel_interval pixels, its quality beats min_quality
// (setting_minTraceQuality = 3) and idepth_min + idepth_max > 0.
bool CanActivate(const ImmaturePoint& point, float max_pixel_interval = 8.0f,
                 float min_quality = 3.0f);

struct ActivationOptions {
  int iterations = 3;           // setting_GNItsOnPointActivation
  float min_hessian = 100.0f;   // setting_minIdepthH_act: weaker points are not activated
  int min_inliers = 1;          // DSO's minObs
  float initial_lambda = 0.1f;  // Levenberg-Marquardt damping (×0.5 on accept, ×5 on reject)
  // Energies of the first linearization are clamped at this × the threshold (DSO: 1000, so
  // that the first step is judged against nearly unclamped energies).
  float first_outlier_slack = 1000.0f;
  // Relative step |δρ| < this·ρ ends the iterations.
  float convergence = 1e-4f;

  template <class V>
  void VisitFields(V&& v) {
    v("iterations", iterations);
    v("min_hessian", min_hessian);
    v("min_inliers", min_inliers);
    v("initial_lambda", initial_lambda);
    v("first_outlier_slack", first_outlier_slack);
    v("convergence", convergence);
  }
  // Throws InputError naming the option ("activation.*").
  void Validate() const;
};

// One window keyframe the candidate is fitted against.
struct ActivationTarget {
  const FramePyramid* frame = nullptr;  // level 0 is read
  HostToTarget host_to_target;
  // Pattern energy above which the residual is an outlier (DSO: the immature point's own
  // threshold, 8·12², for every target).
  float energy_threshold = kPatternOutlierEnergy;
};

// A residual's state at the end of the fit (DSO's ImmaturePointTemporaryResidual::state_state).
enum class ImmatureResidualState { kInlier, kOutlier, kOob };

struct ActivationResult {
  float idepth = 0.0f;
  float hessian = 0.0f;  // H_dd = Σ w·J² over the targets' pattern pixels (inliers and outliers)
  float energy = 0.0f;   // Σ of the (clamped) pattern energies
  int num_inliers = 0;
  std::vector<ImmatureResidualState> states;  // [targets]
};

// Why OptimizeImmaturePoint gave no result. DSO keeps a too-weak candidate for later and
// deletes one without inliers (or a non-finite depth).
enum class ActivationFailure { kWeak, kNoInliers };

// DSO's optimizeImmaturePoint: Levenberg-Marquardt on the inverse depth alone, from the
// interval's midpoint, over all targets' pattern residuals (Huber, gradient weights).
// nullopt when H_dd < min_hessian at any linearization, or fewer than min_inliers targets
// are inliers at the end; `failure`, when given, says which.
std::optional<ActivationResult> OptimizeImmaturePoint(const ImmaturePoint& point,
                                                      std::span<const ActivationTarget> targets,
                                                      const ActivationOptions& options = {},
                                                      ActivationFailure* failure = nullptr);

}  // namespace mgso::odometry
