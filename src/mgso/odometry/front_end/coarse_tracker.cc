#include "mgso/odometry/front_end/coarse_tracker.h"

#include <cmath>

#include <Eigen/Cholesky>

#include "mgso/image/bilinear.h"
#include "mgso/odometry/pixel_jacobian.h"
#include "mgso/util/error.h"

namespace mgso::odometry {

void CoarseTrackerOptions::Validate() const {
  Require(!iterations.empty(), "odometry.tracker.iterations", "needs at least one level");
  for (int n : iterations) Require(n >= 0, "odometry.tracker.iterations", "must be non-negative");
  Require(initial_lambda > 0, "odometry.tracker.initial_lambda", "must be positive");
  Require(huber > 0, "odometry.tracker.huber", "must be positive");
  Require(cutoff > huber, "odometry.tracker.cutoff", "must exceed the Huber threshold");
  Require(max_cutoff_factor >= 1, "odometry.tracker.max_cutoff_factor", "must be at least 1");
  Require(abort_factor >= 1, "odometry.tracker.abort_factor", "must be at least 1");
  Require(retrack_threshold >= 1, "odometry.tracker.retrack_threshold", "must be at least 1");
  Require(min_inlier_fraction >= 0 && min_inlier_fraction <= 1,
          "odometry.tracker.min_inlier_fraction", "must be in [0, 1]");
  Require(min_points >= 1, "odometry.tracker.min_points", "must be at least 1");
  Require(scale_translation > 0 && scale_rotation > 0 && scale_a > 0 && scale_b > 0,
          "odometry.tracker.scale_*", "must be positive");
}

CoarseTracker::CoarseTracker(const Options& options, PhotometricMode mode)
    : options_(options), mode_(mode), prior_(AffinePriorFor(mode)) {
  options_.Validate();
}

void CoarseTracker::SetReference(std::shared_ptr<const PreparedFrame> reference,
                                 const AffineBrightness& reference_brightness,
                                 const std::vector<ReferencePoint>& points) {
  MGSO_CHECK(reference != nullptr, "null reference frame");
  MGSO_CHECK(reference->pyramid.num_levels() <= kMaxPyramidLevels, "too many pyramid levels");
  reference_ = std::move(reference);
  reference_brightness_ = reference_brightness;
  levels_ = BuildReferenceDepth(reference_->pyramid, points, options_.robust_coarse_depth);
  int max_points = 0;
  for (const ReferenceLevel& level : levels_) max_points = std::max(max_points, level.size());
  for (auto* buffer : {&buf_u_, &buf_v_, &buf_idepth_, &buf_dx_, &buf_dy_, &buf_residual_,
                       &buf_weight_, &buf_ref_color_}) {
    buffer->resize(max_points);
  }
  jacobian_rows_.resize(max_points, 9);
}

int CoarseTracker::IterationsAt(int level) const {
  const auto& it = options_.iterations;
  return it[std::min<std::size_t>(level, it.size() - 1)];
}

Vec2d CoarseTracker::RelativeBrightnessTo(const PreparedFrame& frame,
                                          const AffineBrightness& b) const {
  return RelativeBrightness(reference_->exposure, frame.exposure, reference_brightness_, b);
}

Eigen::Matrix<double, 8, 1> CoarseTracker::VariableScale() const {
  Eigen::Matrix<double, 8, 1> s;
  s << options_.scale_translation, options_.scale_translation, options_.scale_translation,
      options_.scale_rotation, options_.scale_rotation, options_.scale_rotation, options_.scale_a,
      options_.scale_b;
  return s;
}

CoarseTracker::Energy CoarseTracker::ComputeResiduals(const PreparedFrame& frame, int level,
                                                      const SE3d& frame_from_ref,
                                                      const AffineBrightness& brightness,
                                                      double cutoff) {
  const ReferenceLevel& ref = levels_[level];
  const PinholeCamera& camera = frame.pyramid.cameras[level];
  const ImageGradF& image = frame.pyramid.images[level];
  const float fx = static_cast<float>(camera.fx);
  const float fy = static_cast<float>(camera.fy);
  const float cx = static_cast<float>(camera.cx);
  const float cy = static_cast<float>(camera.cy);
  const Mat3f K_inv = camera.KInverse().cast<float>();
  const Mat3f R_K_inv = frame_from_ref.rotation_matrix().cast<float>() * K_inv;
  const Vec3f t = frame_from_ref.translation().cast<float>();
  const Vec2d relative = RelativeBrightnessTo(frame, brightness);
  const float a_rel = static_cast<float>(relative[0]);
  const float b_rel = static_cast<float>(relative[1]);
  const float huber = static_cast<float>(options_.huber);
  const float cut = static_cast<float>(cutoff);
  const float base_cut = static_cast<float>(options_.cutoff);
  const float max_energy = 2.0f * huber * cut - huber * huber;
  const float w_max = static_cast<float>(image.width() - 3);
  const float h_max = static_cast<float>(image.height() - 3);

  Energy e;
  double flow_t = 0;
  double flow_rt = 0;
  int flow_count = 0;
  int n = 0;
  for (int i = 0; i < ref.size(); ++i) {
    const float id = ref.idepth[i];
    const float x = ref.u[i];
    const float y = ref.v[i];
    const Vec3f pt = R_K_inv * Vec3f(x, y, 1.0f) + t * id;
    const float u = pt.x() / pt.z();
    const float v = pt.y() / pt.z();
    const float ku = fx * u + cx;
    const float kv = fy * v + cy;
    const float new_idepth = id / pt.z();

    if (level == 0 && i % 32 == 0) {
      // Translation alone (±t, so that a pure rotation counts nothing) and the full motion.
      const Vec3f ray = K_inv * Vec3f(x, y, 1.0f);
      for (const float sign : {1.0f, -1.0f}) {
        const Vec3f p_t = ray + sign * t * id;
        const float du = fx * p_t.x() / p_t.z() + cx - x;
        const float dv = fy * p_t.y() / p_t.z() + cy - y;
        flow_t += static_cast<double>(du * du + dv * dv);
      }
      flow_rt += static_cast<double>((ku - x) * (ku - x) + (kv - y) * (kv - y));
      flow_count += 2;
    }

    if (!(ku > 2 && kv > 2 && ku < w_max && kv < h_max && new_idepth > 0)) continue;
    float hit[3];
    SampleBilinear(image, ku, kv, hit);
    if (!std::isfinite(hit[0])) continue;
    const float residual = hit[0] - (a_rel * ref.color[i] + b_rel);
    const float abs_r = std::abs(residual);
    const float hw = abs_r < huber ? 1.0f : huber / abs_r;
    ++e.num_terms;
    if (abs_r < base_cut) ++e.num_inliers;
    if (abs_r > cut) {
      e.energy += static_cast<double>(max_energy);
      ++e.num_saturated;
      continue;
    }
    e.energy += static_cast<double>(hw * residual * residual * (2.0f - hw));
    buf_u_[n] = u;
    buf_v_[n] = v;
    buf_idepth_[n] = new_idepth;
    buf_dx_[n] = fx * hit[1];
    buf_dy_[n] = fy * hit[2];
    buf_residual_[n] = residual;
    buf_weight_[n] = hw;
    buf_ref_color_[n] = ref.color[i];
    ++n;
  }
  num_buffered_ = n;
  buffered_a_rel_ = a_rel;
  e.flow.translation = flow_t / (flow_count + 0.1);
  e.flow.rotation = 0.0;
  e.flow.full = flow_rt / (flow_count + 0.1);
  return e;
}

void CoarseTracker::ComputeNormalEquations(Eigen::Matrix<double, 8, 8>* hessian,
                                           Eigen::Matrix<double, 8, 1>* gradient) {
  // Residual r = I_new(π(T p)) − (a_rel I_ref + b_rel) with a_rel = e^{a − a_ref}·t/t_ref,
  // b_rel = b − a_rel b_ref: ∂r/∂a = a_rel (b_ref − I_ref), ∂r/∂b = −1. Pose columns for the
  // left increment, with (u, v) normalized and ρ the new inverse depth (see LinearizePoint).
  const float a_rel = buffered_a_rel_;
  const float b_ref = static_cast<float>(reference_brightness_.b);
  const int n = num_buffered_;
  for (int k = 0; k < n; ++k) {
    const float u = buf_u_[k];
    const float v = buf_v_[k];
    const float id = buf_idepth_[k];
    const float dx = buf_dx_[k];
    const float dy = buf_dy_[k];
    const float sw = std::sqrt(buf_weight_[k]);
    auto row = jacobian_rows_.row(k);
    // √w · IntensityFromPoseRow(dx, dy, u, v, id) (pixel_jacobian.h), with the weight
    // multiplied in first as DSO does (a different rounding than weighting the helper's
    // result, so written out here; LinearizePoint's test checks the helper's form).
    row[0] = sw * id * dx;
    row[1] = sw * id * dy;
    row[2] = -sw * id * (u * dx + v * dy);
    row[3] = -sw * (u * v * dx + (1 + v * v) * dy);
    row[4] = sw * (u * v * dy + (1 + u * u) * dx);
    row[5] = sw * (u * dy - v * dx);
    row[6] = sw * a_rel * (b_ref - buf_ref_color_[k]);
    row[7] = -sw;
    row[8] = sw * buf_residual_[k];
  }
  const auto rows = jacobian_rows_.topRows(n);
  const Eigen::Matrix<float, 9, 9> normal = rows.transpose() * rows;
  const double inv_n = n > 0 ? 1.0 / n : 0.0;
  const Eigen::Matrix<double, 8, 1> s = VariableScale();
  *hessian =
      s.asDiagonal() * (normal.topLeftCorner<8, 8>().cast<double>() * inv_n) * s.asDiagonal();
  *gradient = s.asDiagonal() * (normal.topRightCorner<8, 1>().cast<double>() * inv_n);
}

bool CoarseTracker::LinearizePoint(const PreparedFrame& frame, int level, int point,
                                   const SE3d& frame_from_ref, const AffineBrightness& brightness,
                                   PointLinearization* out) const {
  const ReferenceLevel& ref = levels_[level];
  const PinholeCamera& camera = frame.pyramid.cameras[level];
  const ImageGradF& image = frame.pyramid.images[level];
  const Vec3d p = frame_from_ref.rotation_matrix() * camera.KInverse() *
                      Vec3d(ref.u[point], ref.v[point], 1.0) +
                  frame_from_ref.translation() * double{ref.idepth[point]};
  const double u = p.x() / p.z();
  const double v = p.y() / p.z();
  const float ku = static_cast<float>(camera.fx * u + camera.cx);
  const float kv = static_cast<float>(camera.fy * v + camera.cy);
  if (!InsideForBilinear(ku, kv, image.width(), image.height())) return false;
  float hit[3];
  SampleBilinear(image, ku, kv, hit);
  const Vec2d rel = RelativeBrightnessTo(frame, brightness);
  const double color = ref.color[point];
  const double idepth = ref.idepth[point];
  out->residual = static_cast<float>(double{hit[0]} - (rel[0] * color + rel[1]));
  const float id = static_cast<float>(idepth / p.z());
  const float dx = static_cast<float>(camera.fx) * hit[1];
  const float dy = static_cast<float>(camera.fy) * hit[2];
  const float fu = static_cast<float>(u);
  const float fv = static_cast<float>(v);
  const std::array<float, 6> pose = IntensityFromPoseRow(dx, dy, fu, fv, id);
  out->jacobian << pose[0], pose[1], pose[2], pose[3], pose[4], pose[5],
      static_cast<float>(rel[0] * (reference_brightness_.b - color)), -1.0f;
  // The same pose columns before the chain with the image gradient: d(pixel)/dξ for the
  // left increment, rows [fx ·; fy ·] of [ρ, 0, −ρu, −uv, 1+u², −v; 0, ρ, −ρv, −(1+v²), uv, u].
  const double rho = idepth / p.z();
  out->pixel = Vec2d(camera.fx * u + camera.cx, camera.fy * v + camera.cy);
  out->d_pixel_d_pose = PixelFromPoseJacobian(camera.fx, camera.fy, u, v, rho);
  return true;
}

const char* CoarseTrackFailureName(CoarseTrackFailure failure) {
  switch (failure) {
    case CoarseTrackFailure::kNone:
      return "none";
    case CoarseTrackFailure::kRmseAbort:
      return "rmse above the abort bound";
    case CoarseTrackFailure::kNotFinite:
      return "no finite residual at level 0";
    case CoarseTrackFailure::kBrightnessA:
      return "|a| above max_abs_a";
    case CoarseTrackFailure::kBrightnessB:
      return "|b| above max_abs_b";
    case CoarseTrackFailure::kRelativeBrightness:
      return "relative brightness beyond its limits";
    case CoarseTrackFailure::kTooFewPoints:
      return "fewer than min_points";
    case CoarseTrackFailure::kFewInliers:
      return "inlier fraction below min_inlier_fraction";
  }
  return "unknown";
}

CoarseTracker::Energy CoarseTracker::OptimizeLevel(const PreparedFrame& frame, int level,
                                                   SE3d* frame_from_ref,
                                                   AffineBrightness* brightness,
                                                   int* cutoff_factor) {
  const Eigen::Matrix<double, 8, 1> scale = VariableScale();
  *cutoff_factor = 1;
  Energy old = ComputeResiduals(frame, level, *frame_from_ref, *brightness, options_.cutoff);
  while (old.saturated_fraction() > options_.saturated_repeat_fraction &&
         *cutoff_factor < options_.max_cutoff_factor) {
    *cutoff_factor *= 2;
    old = ComputeResiduals(frame, level, *frame_from_ref, *brightness,
                           options_.cutoff * *cutoff_factor);
  }
  Eigen::Matrix<double, 8, 8> hessian;
  Eigen::Matrix<double, 8, 1> gradient;
  ComputeNormalEquations(&hessian, &gradient);

  double lambda = options_.initial_lambda;
  for (int iteration = 0; iteration < IterationsAt(level); ++iteration) {
    Eigen::Matrix<double, 8, 8> damped = hessian;
    damped.diagonal() *= 1.0 + lambda;
    Eigen::Matrix<double, 8, 1> increment = Eigen::Matrix<double, 8, 1>::Zero();
    if (prior_.fix_a && prior_.fix_b) {
      increment.head<6>() = damped.topLeftCorner<6, 6>().ldlt().solve(-gradient.head<6>());
    } else {
      increment = damped.ldlt().solve(-gradient);
    }
    if (lambda < options_.lambda_extrapolation_limit) {
      increment *= std::sqrt(std::sqrt(options_.lambda_extrapolation_limit / lambda));
    }
    Eigen::Matrix<double, 8, 1> step = scale.cwiseProduct(increment);
    if (!step.allFinite()) step.setZero();

    const SE3d candidate_pose = SE3d::Exp(step.head<6>()) * *frame_from_ref;
    AffineBrightness candidate_brightness = *brightness;
    candidate_brightness.a += step[6];
    candidate_brightness.b += step[7];
    const Energy candidate = ComputeResiduals(frame, level, candidate_pose, candidate_brightness,
                                              options_.cutoff * *cutoff_factor);
    const bool accept = candidate.energy / candidate.num_terms < old.energy / old.num_terms;
    if (accept) {
      ComputeNormalEquations(&hessian, &gradient);
      old = candidate;
      *brightness = candidate_brightness;
      *frame_from_ref = candidate_pose;
      lambda *= 0.5;
    } else {
      lambda *= 4.0;
      if (lambda < options_.lambda_extrapolation_limit) {
        lambda = options_.lambda_extrapolation_limit;
      }
    }
    if (!(increment.norm() > options_.convergence)) break;
  }
  return old;
}

CoarseTrackFailure CoarseTracker::CheckResult(const PreparedFrame& frame,
                                              const CoarseTrackAttempt& attempt) const {
  const AffineBrightness& brightness = attempt.brightness;
  if (!std::isfinite(attempt.rmse[0])) return CoarseTrackFailure::kNotFinite;
  if (!prior_.fix_a && std::abs(brightness.a) > options_.max_abs_a) {
    return CoarseTrackFailure::kBrightnessA;
  }
  if (!prior_.fix_b && std::abs(brightness.b) > options_.max_abs_b) {
    return CoarseTrackFailure::kBrightnessB;
  }
  if (mode_ == PhotometricMode::kFree) {
    const Vec2d relative = RelativeBrightnessTo(frame, brightness);
    if (std::abs(std::log(relative[0])) > options_.max_abs_log_relative_a ||
        std::abs(relative[1]) > options_.max_abs_relative_b) {
      return CoarseTrackFailure::kRelativeBrightness;
    }
  }
  if (attempt.num_points < options_.min_points) return CoarseTrackFailure::kTooFewPoints;
  if (attempt.inlier_fraction < options_.min_inlier_fraction) {
    return CoarseTrackFailure::kFewInliers;
  }
  return CoarseTrackFailure::kNone;
}

CoarseTrackAttempt CoarseTracker::Track(const PreparedFrame& frame,
                                        const SE3d& frame_from_ref_guess,
                                        const AffineBrightness& brightness_guess,
                                        const LevelResiduals& abort_rmse, int coarsest_level) {
  MGSO_CHECK(reference_ != nullptr, "Track() before SetReference()");
  MGSO_CHECK(frame.pyramid.num_levels() == reference_->pyramid.num_levels(),
             "frame and reference pyramids differ");
  CoarseTrackAttempt out;
  SE3d frame_from_ref = frame_from_ref_guess;
  AffineBrightness brightness = brightness_guess;
  Energy last;

  // Coarse to fine. A level that had to raise its cutoff (many saturated residuals: a bad
  // start) runs once more from where it ended, with the original cutoff (DSO).
  const int top = reference_->pyramid.num_levels() - 1;
  const int first_level = coarsest_level < 0 ? top : std::min(coarsest_level, top);
  bool repeated = false;
  for (int level = first_level; level >= 0;) {
    int cutoff_factor = 1;
    last = OptimizeLevel(frame, level, &frame_from_ref, &brightness, &cutoff_factor);
    out.rmse[level] = last.rmse();
    out.flow = last.flow;
    if (out.rmse[level] > options_.abort_factor * abort_rmse[level]) {
      out.failure = CoarseTrackFailure::kRmseAbort;
      return out;
    }
    if (cutoff_factor > 1 && !repeated) {
      repeated = true;
      continue;  // the same level again
    }
    --level;
  }

  out.frame_from_ref = frame_from_ref;
  out.brightness = brightness;
  out.num_points = last.num_terms;
  out.inlier_fraction =
      last.num_terms > 0 ? static_cast<double>(last.num_inliers) / last.num_terms : 0.0;
  out.failure = CheckResult(frame, out);
  out.good = out.failure == CoarseTrackFailure::kNone;
  return out;
}

}  // namespace mgso::odometry
