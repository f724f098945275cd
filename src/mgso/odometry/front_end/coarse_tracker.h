#pragma once
// Frame-to-keyframe alignment (DSO's CoarseTracker::trackNewestCoarse): the pose of a new
// frame relative to the newest keyframe and its affine brightness (a, b), by
// Levenberg-Marquardt on the photometric error of the reference's points, from the coarsest
// pyramid level down to level 0.
//
// Per point and level: p' = R K⁻¹ (u, v, 1) + t·ρ (ρ the inverse depth), residual
// r = I_new(π(p')) − (a_rel·I_ref + b_rel), Huber-weighted (threshold 9); residuals above a
// cutoff (20) count as saturated with a constant energy, and when more than 60 % saturate
// the cutoff doubles (up to 50×) and the level is repeated once. The increment is solved in
// scaled variables (translation ×0.5, rotation ×1, a ×10, b ×1000) and applied on the left:
// T ← Exp(δ) T.
//
// Owned and used by the tracking thread only.

#include <array>
#include <memory>
#include <vector>

#include "mgso/geometry/se3.h"
#include "mgso/odometry/affine_brightness.h"
#include "mgso/odometry/front_end/frame.h"
#include "mgso/odometry/front_end/reference_depth.h"
#include "mgso/util/options.h"

namespace mgso::odometry {

inline constexpr int kMaxPyramidLevels = 6;
using LevelResiduals = std::array<double, kMaxPyramidLevels>;

inline LevelResiduals UnknownLevelResiduals() {
  LevelResiduals r;
  r.fill(std::numeric_limits<double>::quiet_NaN());
  return r;
}

struct CoarseTrackerOptions {
  // LM iterations per pyramid level, level 0 first (DSO: {10, 20, 50, 50, 50}); levels past
  // the list use its last value.
  std::vector<int> iterations = {10, 20, 50, 50, 50};
  double initial_lambda = 0.01;
  // Below this λ the step is extrapolated by (limit/λ)^¼ (DSO's lambdaExtrapolationLimit).
  double lambda_extrapolation_limit = 0.001;
  double convergence = 1e-3;  // stop when |increment| is below (scaled variables)
  double huber = 9.0;         // setting_huberTH
  double cutoff = 20.0;       // setting_coarseCutoffTH
  double saturated_repeat_fraction = 0.6;
  int max_cutoff_factor = 50;
  // A level whose RMSE exceeds this factor times the best so far aborts the attempt.
  double abort_factor = 1.5;
  // The hypothesis search stops at an RMSE below this factor times the last frame's.
  double retrack_threshold = 1.5;
  // Rejected brightness estimates (|a|, |b| absolute; |ln a_rel|, |b_rel| relative).
  double max_abs_a = 1.2;
  double max_abs_b = 200.0;
  double max_abs_log_relative_a = 1.5;
  double max_abs_relative_b = 200.0;
  // MGSO's check that the alignment actually found the reference (DSO has none and keeps
  // tracking garbage after a scene cut): at level 0 at least this fraction of the points
  // that project into the image must have |r| below the base cutoff, and at least
  // min_points must project into the image.
  double min_inlier_fraction = 0.4;
  int min_points = 40;
  // Variable scaling (DSO's SCALE_XI_TRANS, SCALE_XI_ROT, SCALE_A, SCALE_B).
  double scale_translation = 0.5;
  double scale_rotation = 1.0;
  double scale_a = 10.0;
  double scale_b = 1000.0;
  // Coarse levels' depth from the weighted median of the points in each pixel (MGSO) rather
  // than DSO's weighted mean, so that a minority of wrong depths cannot shift them.
  bool robust_coarse_depth = true;

  template <class V>
  void VisitFields(V&& v) {
    v("iterations", iterations);
    v("initial_lambda", initial_lambda);
    v("lambda_extrapolation_limit", lambda_extrapolation_limit);
    v("convergence", convergence);
    v("huber", huber);
    v("cutoff", cutoff);
    v("saturated_repeat_fraction", saturated_repeat_fraction);
    v("max_cutoff_factor", max_cutoff_factor);
    v("abort_factor", abort_factor);
    v("retrack_threshold", retrack_threshold);
    v("max_abs_a", max_abs_a);
    v("max_abs_b", max_abs_b);
    v("max_abs_log_relative_a", max_abs_log_relative_a);
    v("max_abs_relative_b", max_abs_relative_b);
    v("min_inlier_fraction", min_inlier_fraction);
    v("min_points", min_points);
    v("scale_translation", scale_translation);
    v("scale_rotation", scale_rotation);
    v("scale_a", scale_a);
    v("scale_b", scale_b);
    v("robust_coarse_depth", robust_coarse_depth);
  }
  void Validate() const;
};

// DSO's flow indicators, measured on every 32nd level-0 point: the mean squared pixel shift
// for the translation only (±t), for the rotation only (not used, 0), and for the full motion.
struct FlowIndicators {
  double translation = 0.0;
  double rotation = 0.0;
  double full = 0.0;
};

// Why an attempt is not good (CoarseTrackAttempt::failure).
enum class CoarseTrackFailure {
  kNone,                // good
  kRmseAbort,           // a level's RMSE exceeded abort_factor × the given bound
  kNotFinite,           // the level-0 RMSE is not finite (no point landed in the image)
  kBrightnessA,         // |a| > max_abs_a
  kBrightnessB,         // |b| > max_abs_b
  kRelativeBrightness,  // the brightness relative to the reference beyond its limits
  kTooFewPoints,        // fewer than min_points at level 0
  kFewInliers,          // inlier fraction below min_inlier_fraction
};
const char* CoarseTrackFailureName(CoarseTrackFailure failure);

struct CoarseTrackAttempt {
  bool good = false;  // converged, within the brightness limits, not aborted
  CoarseTrackFailure failure = CoarseTrackFailure::kNone;  // why not good
  SE3d frame_from_ref;          // maps reference-keyframe coordinates to the frame's
  AffineBrightness brightness;  // the frame's (a, b)
  LevelResiduals rmse = UnknownLevelResiduals();  // per level; NaN where not reached
  FlowIndicators flow;
  double inlier_fraction = 0.0;  // at level 0 (see min_inlier_fraction)
  int num_points = 0;            // level-0 points inside the image
};

class CoarseTracker {
 public:
  using Options = CoarseTrackerOptions;

  CoarseTracker(const Options& options, PhotometricMode mode);

  // The newest keyframe, its brightness and the window's points seen in it.
  void SetReference(std::shared_ptr<const PreparedFrame> reference,
                    const AffineBrightness& reference_brightness,
                    const std::vector<ReferencePoint>& points);
  bool has_reference() const { return reference_ != nullptr; }
  const PreparedFrame& reference() const { return *reference_; }
  const AffineBrightness& reference_brightness() const { return reference_brightness_; }
  const std::vector<ReferenceLevel>& reference_levels() const { return levels_; }

  // One coarse-to-fine alignment from the given guess. A level whose RMSE exceeds
  // abort_factor × abort_rmse[level] ends the attempt (NaN entries never abort).
  // coarsest_level < 0: start at the pyramid's coarsest level.
  CoarseTrackAttempt Track(const PreparedFrame& frame, const SE3d& frame_from_ref_guess,
                           const AffineBrightness& brightness_guess,
                           const LevelResiduals& abort_rmse, int coarsest_level = -1);

  // The residual of one point at one level under a pose and brightness: exposed for the
  // Jacobian tests. Returns false if the point leaves the image.
  struct PointLinearization {
    float residual = 0;
    Eigen::Matrix<float, 8, 1> jacobian;         // d r / d (translation, rotation, a, b), unscaled
    Vec2d pixel;                                 // where the point lands at this level
    Eigen::Matrix<double, 2, 6> d_pixel_d_pose;  // the geometric part of the pose columns
  };
  bool LinearizePoint(const PreparedFrame& frame, int level, int point, const SE3d& frame_from_ref,
                      const AffineBrightness& brightness, PointLinearization* out) const;

  const Options& options() const { return options_; }

 private:
  struct Energy {
    double energy = 0;
    int num_terms = 0;
    int num_saturated = 0;
    int num_inliers = 0;  // |r| below the base cutoff
    FlowIndicators flow;
    double rmse() const { return std::sqrt(energy / num_terms); }
    double saturated_fraction() const {
      return num_terms > 0 ? static_cast<double>(num_saturated) / num_terms : 1.0;
    }
  };

  // DSO's calcRes: energy and the warped points' buffers for ComputeNormalEquations.
  Energy ComputeResiduals(const PreparedFrame& frame, int level, const SE3d& frame_from_ref,
                          const AffineBrightness& brightness, double cutoff);
  // DSO's calcGS over the buffers of the last ComputeResiduals, in scaled variables,
  // normalized by the term count.
  void ComputeNormalEquations(Eigen::Matrix<double, 8, 8>* hessian,
                              Eigen::Matrix<double, 8, 1>* gradient);
  Vec2d RelativeBrightnessTo(const PreparedFrame& frame, const AffineBrightness& b) const;
  Eigen::Matrix<double, 8, 1> VariableScale() const;
  int IterationsAt(int level) const;
  // Track's work at one level: the residuals (with the cutoff raised while too many are
  // saturated), then Levenberg-Marquardt on the pose and brightness. Returns the level's
  // final energy; *cutoff_factor is the factor the level ended with.
  Energy OptimizeLevel(const PreparedFrame& frame, int level, SE3d* frame_from_ref,
                       AffineBrightness* brightness, int* cutoff_factor);
  // Track's acceptance tests after level 0: kNone when the result is good.
  CoarseTrackFailure CheckResult(const PreparedFrame& frame,
                                 const CoarseTrackAttempt& attempt) const;

  Options options_;
  PhotometricMode mode_;
  AffinePrior prior_;
  std::shared_ptr<const PreparedFrame> reference_;
  AffineBrightness reference_brightness_;
  std::vector<ReferenceLevel> levels_;

  // Buffers of the points inside the image after ComputeResiduals (structure of arrays,
  // sized once per reference; no allocation per call).
  int num_buffered_ = 0;
  float buffered_a_rel_ = 1.0f;  // a_rel of the buffered residuals
  std::vector<float> buf_u_;     // normalized coordinates in the new frame
  std::vector<float> buf_v_;
  std::vector<float> buf_idepth_;  // inverse depth in the new frame
  std::vector<float> buf_dx_;      // image gradient × focal length
  std::vector<float> buf_dy_;
  std::vector<float> buf_residual_;
  std::vector<float> buf_weight_;  // Huber weight
  std::vector<float> buf_ref_color_;
  Eigen::Matrix<float, Eigen::Dynamic, 9> jacobian_rows_;  // [N, 9]: √w·J (8) and √w·r
};

}  // namespace mgso::odometry
