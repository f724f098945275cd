#include "mgso/odometry/back_end/immature_point.h"

#include <algorithm>
#include <cmath>

#include "mgso/image/bilinear.h"
#include "mgso/odometry/pattern_lanes.h"
#include "mgso/util/error.h"
#include "mgso/util/options.h"

namespace mgso::odometry {
namespace {

// √(x² + y²) for pixel offsets (no overflow to guard against; std::hypot costs ~10× more
// and showed in the profile of the per-frame traces).
inline float Norm(float x, float y) { return std::sqrt(x * x + y * y); }

// Capacity of the search's energy buffer (DSO's `errors[100]`).
constexpr int kMaxTraceSteps = 99;
// Energy added for a pattern pixel that cannot be sampled (DSO: 1e5 for a non-finite value).
constexpr float kOutsideEnergy = 1e5f;

// Intensity (channel 0) of the bilinear surface of an (I, Ix, Iy) image; the search reads
// only the intensity.
inline float SampleIntensity(const ImageGradF& image, float x, float y) {
  const int ix = static_cast<int>(x);
  const int iy = static_cast<int>(y);
  const float dx = x - static_cast<float>(ix);
  const float dy = y - static_cast<float>(iy);
  const float* p0 = image.row(iy) + 3 * ix;
  const float* p1 = p0 + 3 * static_cast<std::ptrdiff_t>(image.width());
  const float top = p0[0] + dx * (p0[3] - p0[0]);
  const float bottom = p1[0] + dx * (p1[3] - p1[0]);
  return top + dy * (bottom - top);
}

}  // namespace

const char* TraceStatusName(TraceStatus status) {
  switch (status) {
    case TraceStatus::kGood:
      return "good";
    case TraceStatus::kOob:
      return "oob";
    case TraceStatus::kOutlier:
      return "outlier";
    case TraceStatus::kSkipped:
      return "skipped";
    case TraceStatus::kBadCondition:
      return "bad_condition";
    case TraceStatus::kUninitialized:
      return "uninitialized";
  }
  return "?";
}

void TraceOptions::Validate() const {
  Require(max_pixel_search > 0, "odometry.trace.max_pixel_search", "must be positive");
  Require(slack_interval >= 0, "odometry.trace.slack_interval", "must be non-negative");
  Require(min_improvement_factor > 0, "odometry.trace.min_improvement_factor", "must be positive");
  Require(step_size > 0, "odometry.trace.step_size", "must be positive");
  Require(max_steps >= 1 && max_steps <= kMaxTraceSteps, "odometry.trace.max_steps",
          "must be in [1, 99]");
  Require(min_test_radius >= 0, "odometry.trace.min_test_radius", "must be non-negative");
  Require(gn_iterations >= 0, "odometry.trace.gn_iterations", "must be non-negative");
  Require(gn_threshold >= 0, "odometry.trace.gn_threshold", "must be non-negative");
  Require(gn_max_step > 0, "odometry.trace.gn_max_step", "must be positive");
  Require(outlier_slack > 0, "odometry.trace.outlier_slack", "must be positive");
  Require(border >= kPatternPadding, "odometry.trace.border",
          "must be at least the pattern's radius (2)");
  Require(min_scale_change > 0 && min_scale_change < max_scale_change,
          "odometry.trace.min_scale_change", "must be positive and below trace.max_scale_change");
}

void ActivationOptions::Validate() const {
  Require(iterations >= 0, "odometry.activation.iterations", "must be non-negative");
  Require(min_hessian >= 0, "odometry.activation.min_hessian", "must be non-negative");
  Require(min_inliers >= 0, "odometry.activation.min_inliers", "must be non-negative");
  Require(initial_lambda >= 0, "odometry.activation.initial_lambda", "must be non-negative");
  Require(first_outlier_slack >= 1, "odometry.activation.first_outlier_slack",
          "must be at least 1");
  Require(convergence >= 0, "odometry.activation.convergence", "must be non-negative");
}

HostToTarget HostToTarget::Make(const SE3d& target_from_host, const PinholeCamera& camera,
                                const Vec2d& relative_brightness) {
  const Eigen::Matrix3d k = camera.K();
  const Eigen::Matrix3d r = target_from_host.rotation_matrix();
  HostToTarget out;
  out.rki = (r * camera.KInverse()).cast<float>();
  out.krki = (k * r * camera.KInverse()).cast<float>();
  out.t = target_from_host.translation().cast<float>();
  out.kt = (k * target_from_host.translation()).cast<float>();
  out.fx = static_cast<float>(camera.fx);
  out.fy = static_cast<float>(camera.fy);
  out.cx = static_cast<float>(camera.cx);
  out.cy = static_cast<float>(camera.cy);
  out.a = static_cast<float>(relative_brightness.x());
  out.b = static_cast<float>(relative_brightness.y());
  return out;
}

ImmaturePoint::ImmaturePoint(const FramePyramid& host, const SelectedPixel& pixel)
    : u_(static_cast<float>(pixel.x)), v_(static_cast<float>(pixel.y)), type_(pixel.type) {
  const ImageGradF& image = host.images[0];
  if (pixel.x < kPatternPadding || pixel.y < kPatternPadding ||
      pixel.x >= image.width() - kPatternPadding || pixel.y >= image.height() - kPatternPadding) {
    return;
  }
  for (int k = 0; k < kPatternSize; ++k) {
    const float* p = &image(pixel.x + kResidualPattern[k][0], pixel.y + kResidualPattern[k][1]);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) return;
    const Eigen::Vector2f gradient(p[1], p[2]);
    color_[k] = p[0];
    gradient_tensor_ += gradient * gradient.transpose();
    // DSO weights by the plain image gradient here (not the response-weighted |∇I|²).
    weights_[k] = GradientWeight(gradient.squaredNorm());
  }
  valid_ = true;
}

namespace {

// DSO's traceOn constants.
// A match locates the point along the line to within kMatchErrorFloor·(1 + (a + b)/a)
// pixels (errorInPixel = 0.2 + 0.2·(a+b)/a), and at most kMaxMatchError.
constexpr float kMatchErrorFloor = 0.2f;
constexpr float kMaxMatchError = 10.0f;
// The discrete search takes ⌊dist / step + 1.9999⌋ positions: both ends of the segment.
constexpr float kSearchStepsRounding = 1.9999f;
// An energy above any a search can find (DSO's 1e10).
constexpr float kNoEnergy = 1e10f;
// A search over more positions than this measures the match's uniqueness; a shorter one may
// only lower the quality.
constexpr int kMinStepsForQuality = 10;

}  // namespace

// The pattern turned by the in-plane rotation (DSO's rotatePattern) and the host's
// intensities mapped to the target's brightness (a_ht·I_host + b_ht).
struct trace_internal::TracePattern {
  std::array<Eigen::Vector2f, kPatternSize> offset;
  std::array<float, kPatternSize> predicted;
};

namespace {

using trace_internal::TracePattern;

TracePattern RotatedPattern(const HostToTarget& host_to_target,
                            const std::array<float, kPatternSize>& color) {
  const Eigen::Matrix2f plane = host_to_target.krki.topLeftCorner<2, 2>();
  TracePattern pattern;
  for (int k = 0; k < kPatternSize; ++k) {
    pattern.offset[k] = plane * Eigen::Vector2f(static_cast<float>(kResidualPattern[k][0]),
                                                static_cast<float>(kResidualPattern[k][1]));
    pattern.predicted[k] = host_to_target.a * color[k] + host_to_target.b;
  }
  return pattern;
}

// The best of `num_steps` positions (x, y) + i·(dx, dy) by plain Huber energy, as DSO's
// search (the gradient weights enter from the refinement); a pattern pixel that cannot be
// sampled costs kOutsideEnergy. Every position's energy goes to `energies`.
struct DiscreteMatch {
  float u = 0.0f;
  float v = 0.0f;
  float energy = kNoEnergy;
  int index = -1;
};
DiscreteMatch SearchAlongLine(const ImageGradF& image, const TracePattern& pattern, float x,
                              float y, float dx, float dy, int num_steps, float* energies) {
  // The pattern as vector lanes (pattern_lanes.h): one step's 8 samples at once.
  using lanes::F8;
  using lanes::I8;
  F8 pattern_x, pattern_y, predicted_lanes;
  for (int k = 0; k < kPatternSize; ++k) {
    pattern_x[k] = pattern.offset[k].x();
    pattern_y[k] = pattern.offset[k].y();
    predicted_lanes[k] = pattern.predicted[k];
  }
  const float max_x = static_cast<float>(image.width() - 1);
  const float max_y = static_cast<float>(image.height() - 1);
  DiscreteMatch best{x, y, kNoEnergy, -1};
  for (int i = 0; i < num_steps; ++i) {
    const F8 px = x + pattern_x;
    const F8 py = y + pattern_y;
    const I8 sampled = (px >= 0.0f) & (py >= 0.0f) & (px < max_x) & (py < max_y);
    F8 sample{};
    for (int k = 0; k < kPatternSize; ++k) {
      if (sampled[k] != 0) sample[k] = SampleIntensity(image, px[k], py[k]);
    }
    const F8 r = sample - predicted_lanes;
    const F8 hw = lanes::HuberWeights(r);
    const F8 huber = hw * r * r * (2.0f - hw);
    const float energy = lanes::LaneSum(sampled != 0 ? huber : lanes::Splat(kOutsideEnergy));
    energies[i] = energy;
    if (energy < best.energy) best = {x, y, energy, i};
    x += dx;
    y += dy;
  }
  return best;
}

// vᵀ G v with the roundings of Eigen's `v.dot(G * v)` as GCC compiles it out of line
// (each sum one fma over the first product), written out: inlined into a smaller caller,
// Eigen's expression gets fused in another order, and the traces (so every trajectory)
// changed in the last bits (scripts/check_bit_equal.sh).
float QuadraticForm(const Eigen::Matrix2f& g, const Eigen::Vector2f& v) {
  const float gv0 = std::fma(v.y(), g(0, 1), v.x() * g(0, 0));
  const float gv1 = std::fma(v.y(), g(1, 1), v.x() * g(1, 0));
  return std::fma(v.y(), gv1, v.x() * gv0);
}

// The lowest energy more than `radius` positions away from the best one (uniqueness).
float SecondBestEnergy(const float* energies, int num_steps, int best_index, int radius) {
  float second_best = kNoEnergy;
  for (int i = 0; i < num_steps; ++i) {
    if ((i < best_index - radius || i > best_index + radius) && energies[i] < second_best) {
      second_best = energies[i];
    }
  }
  return second_best;
}

// The inverse-depth interval of a match at (u, v) ± error pixels along the unit direction
// (dx, dy), through the line's parametrization u(ρ) = (pr_x + kt_x ρ)/(pr_z + kt_z ρ) on its
// dominant axis. Ordered (min ≤ max).
std::pair<float, float> IntervalOfMatch(const Eigen::Vector3f& pr, const Eigen::Vector3f& kt,
                                        float u, float v, float dx, float dy, float error) {
  float new_min;
  float new_max;
  if (dx * dx > dy * dy) {
    const auto idepth_at = [&](float x) { return (pr.z() * x - pr.x()) / (kt.x() - kt.z() * x); };
    new_min = idepth_at(u - error * dx);
    new_max = idepth_at(u + error * dx);
  } else {
    const auto idepth_at = [&](float y) { return (pr.z() * y - pr.y()) / (kt.y() - kt.z() * y); };
    new_min = idepth_at(v - error * dy);
    new_max = idepth_at(v + error * dy);
  }
  if (new_min > new_max) std::swap(new_min, new_max);
  return {new_min, new_max};
}

}  // namespace

struct ImmaturePoint::EpipolarSegment {
  Eigen::Vector3f pr;    // KRK⁻¹ (u, v, 1): the host pixel at infinity in the target
  float p_min_z = 0.0f;  // (target depth)/(host depth) at ρ_min: the patch's scale change
  float u_min = 0.0f, v_min = 0.0f;  // the near end, at ρ_min
  float u_max = 0.0f, v_max = 0.0f;  // the far end: at ρ_max, or max_search pixels on
  float dist = 0.0f;                 // their distance in pixels
};

std::optional<TraceStatus> ImmaturePoint::ProjectInterval(const ImageGradF& image,
                                                          const HostToTarget& host_to_target,
                                                          const TraceOptions& options,
                                                          EpipolarSegment* segment) {
  const int width = image.width();
  const int height = image.height();
  const float max_search = options.max_pixel_search * static_cast<float>(width + height);
  const float lo = static_cast<float>(options.border);
  const float hi_u = static_cast<float>(width - 1 - options.border);
  const float hi_v = static_cast<float>(height - 1 - options.border);
  const auto inside = [&](float x, float y) { return x > lo && y > lo && x < hi_u && y < hi_v; };

  // The near end of the interval (ρ_min, usually 0: the point at infinity).
  const Eigen::Vector3f pr = host_to_target.krki * Eigen::Vector3f(u_, v_, 1.0f);
  const Eigen::Vector3f& kt = host_to_target.kt;
  const Eigen::Vector3f p_min = pr + kt * idepth_min_;
  if (!(p_min.z() > 0.0f)) return Fail(TraceStatus::kOob);
  const float u_min = p_min.x() / p_min.z();
  const float v_min = p_min.y() / p_min.z();
  if (!inside(u_min, v_min)) return Fail(TraceStatus::kOob);

  float u_max;
  float v_max;
  float dist;
  if (bounded()) {
    const Eigen::Vector3f p_max = pr + kt * idepth_max_;
    if (!(p_max.z() > 0.0f)) return Fail(TraceStatus::kOob);
    u_max = p_max.x() / p_max.z();
    v_max = p_max.y() / p_max.z();
    if (!inside(u_max, v_max)) return Fail(TraceStatus::kOob);
    dist = Norm(u_max - u_min, v_max - v_min);
    if (dist < options.slack_interval) {
      // The interval is already shorter than the search could resolve in this frame.
      last_trace_uv_ = Eigen::Vector2f(0.5f * (u_min + u_max), 0.5f * (v_min + v_max));
      last_trace_pixel_interval_ = dist;
      return last_status_ = TraceStatus::kSkipped;
    }
  } else {
    // Unbounded: search max_search pixels from the near end in the direction of growing ρ,
    // d/dρ π(pr + kt ρ) ∝ kt_xy − π·kt_z (DSO takes the direction from ρ = 0.01).
    const float ddx = kt.x() - u_min * kt.z();
    const float ddy = kt.y() - v_min * kt.z();
    const float norm = Norm(ddx, ddy);
    if (!(norm > 0.0f) || !std::isfinite(norm)) {
      // No translation: this frame says nothing about the depth (DSO: kOob, as the direction
      // is NaN, which would discard the point for good).
      last_trace_uv_ = Eigen::Vector2f(u_min, v_min);
      last_trace_pixel_interval_ = max_search;
      return last_status_ = TraceStatus::kBadCondition;
    }
    dist = max_search;
    u_max = u_min + dist * ddx / norm;
    v_max = v_min + dist * ddy / norm;
    if (!inside(u_max, v_max)) return Fail(TraceStatus::kOob);
  }
  *segment = {pr, p_min.z(), u_min, v_min, u_max, v_max, dist};
  return std::nullopt;
}

float ImmaturePoint::MatchErrorBound(const Eigen::Vector2f& segment) const {
  // Small when the pattern's gradients point along the line (a), large when they are across
  // it (b).
  const Eigen::Vector2f normal(segment.y(), -segment.x());
  const float a = QuadraticForm(gradient_tensor_, segment);
  const float b = QuadraticForm(gradient_tensor_, normal);
  return a > 0.0f ? kMatchErrorFloor + kMatchErrorFloor * (a + b) / a
                  : std::numeric_limits<float>::infinity();
}

float ImmaturePoint::RefineAlongLine(const ImageGradF& image, const TracePattern& pattern, float dx,
                                     float dy, const TraceOptions& options, float* best_u,
                                     float* best_v, float best_energy) const {
  // Gauss-Newton along the line with the weighted energy; a rejected step is halved from the
  // last accepted position.
  const int width = image.width();
  const int height = image.height();
  float back_u = *best_u;
  float back_v = *best_v;
  float step_back = 0.0f;
  if (options.gn_iterations > 0) best_energy = kOutsideEnergy;
  for (int it = 0; it < options.gn_iterations; ++it) {
    float h = 1.0f;  // regularizes a flat pattern
    float g = 0.0f;
    float energy = 0.0f;
    for (int k = 0; k < kPatternSize; ++k) {
      const float px = *best_u + pattern.offset[k].x();
      const float py = *best_v + pattern.offset[k].y();
      if (!InsideForBilinear(px, py, width, height)) {
        energy += kOutsideEnergy;
        continue;
      }
      float hit[3];
      SampleBilinear(image, px, py, hit);
      const float r = hit[0] - pattern.predicted[k];
      const float dr = dx * hit[1] + dy * hit[2];  // ∂r/∂(steps along the line)
      const float hw = HuberWeight(r);
      h += hw * dr * dr;
      g += hw * r * dr;
      energy += weights_[k] * weights_[k] * hw * r * r * (2.0f - hw);
    }
    if (energy > best_energy) {
      step_back *= 0.5f;
      *best_u = back_u + step_back * dx;
      *best_v = back_v + step_back * dy;
    } else {
      float step = std::clamp(-g / h, -options.gn_max_step, options.gn_max_step);
      if (!std::isfinite(step)) step = 0.0f;
      back_u = *best_u;
      back_v = *best_v;
      step_back = step;
      *best_u += step * dx;
      *best_v += step * dy;
      best_energy = energy;
    }
    if (std::abs(step_back) < options.gn_threshold) break;
  }
  return best_energy;
}

TraceStatus ImmaturePoint::TraceOn(const FramePyramid& target, const HostToTarget& host_to_target,
                                   const TraceOptions& options) {
  if (last_status_ == TraceStatus::kOob) return last_status_;
  const ImageGradF& image = target.images[0];
  EpipolarSegment line;
  if (const std::optional<TraceStatus> ended =
          ProjectInterval(image, host_to_target, options, &line)) {
    return *ended;
  }
  float dist = line.dist;

  // z of KRK⁻¹p + Kt ρ is (target depth)/(host depth) at ρ: the scale change of the patch.
  if (!(idepth_min_ < 0.0f ||
        (line.p_min_z > options.min_scale_change && line.p_min_z < options.max_scale_change))) {
    return Fail(TraceStatus::kOob);
  }

  // Error bound of a match in pixels along the line.
  const Eigen::Vector2f segment =
      options.step_size * Eigen::Vector2f(line.u_max - line.u_min, line.v_max - line.v_min);
  float error = MatchErrorBound(segment);
  if (bounded() && error * options.min_improvement_factor > dist) {
    last_trace_uv_ =
        Eigen::Vector2f(0.5f * (line.u_min + line.u_max), 0.5f * (line.v_min + line.v_max));
    last_trace_pixel_interval_ = dist;
    return last_status_ = TraceStatus::kBadCondition;
  }
  error = std::min(error, kMaxMatchError);

  // Discrete search, one step_size apart along the unit direction.
  const float dx = segment.x() / dist;
  const float dy = segment.y() / dist;
  const float max_search =
      options.max_pixel_search * static_cast<float>(image.width() + image.height());
  if (dist > max_search) dist = max_search;
  const int num_steps = std::min(static_cast<int>(kSearchStepsRounding + dist / options.step_size),
                                 options.max_steps);
  const TracePattern pattern = RotatedPattern(host_to_target, color_);
  // A deterministic sub-step shift of the start (DSO's randShift), so that the sampling
  // positions of neighbouring points do not align.
  const float shift = line.u_min * 1000.0f - std::floor(line.u_min * 1000.0f);
  std::array<float, kMaxTraceSteps> energies;
  const DiscreteMatch match =
      SearchAlongLine(image, pattern, line.u_min - shift * dx, line.v_min - shift * dy, dx, dy,
                      num_steps, energies.data());

  const float new_quality =
      SecondBestEnergy(energies.data(), num_steps, match.index, options.min_test_radius) /
      match.energy;
  if (new_quality < quality_ || num_steps > kMinStepsForQuality) quality_ = new_quality;

  float best_u = match.u;
  float best_v = match.v;
  const float best_energy =
      RefineAlongLine(image, pattern, dx, dy, options, &best_u, &best_v, match.energy);
  if (!(best_energy < energy_threshold_ * options.outlier_slack)) {
    return Fail(last_status_ == TraceStatus::kOutlier ? TraceStatus::kOob : TraceStatus::kOutlier);
  }

  const auto [new_min, new_max] =
      IntervalOfMatch(line.pr, host_to_target.kt, best_u, best_v, dx, dy, error);
  if (!std::isfinite(new_min) || !std::isfinite(new_max) || new_max < 0.0f) {
    return Fail(TraceStatus::kOutlier);
  }
  idepth_min_ = new_min;
  idepth_max_ = new_max;
  last_trace_uv_ = Eigen::Vector2f(best_u, best_v);
  last_trace_pixel_interval_ = 2.0f * error;
  return last_status_ = TraceStatus::kGood;
}

bool CanActivate(const ImmaturePoint& point, float max_pixel_interval, float min_quality) {
  const TraceStatus s = point.last_status();
  const bool status_ok = s == TraceStatus::kGood || s == TraceStatus::kSkipped ||
                         s == TraceStatus::kBadCondition || s == TraceStatus::kOob;
  return point.valid() && status_ok && point.bounded() &&
         point.last_trace_pixel_interval() < max_pixel_interval && point.quality() > min_quality &&
         point.idepth_min() + point.idepth_max() > 0.0f;
}

namespace {

// One target's pattern at inverse depth ρ (DSO's ImmaturePoint::linearizeResidual): the
// energy Σ w²·Huber(r), and H = Σ w²·hw·J², g = Σ w²·hw·r·J with J = ∂r/∂ρ.
struct TargetLinearization {
  ImmatureResidualState state = ImmatureResidualState::kOob;
  float energy = 0.0f;
  float h = 0.0f;
  float g = 0.0f;
};

TargetLinearization LinearizeTarget(const ImmaturePoint& point, const ActivationTarget& target,
                                    float idepth, float energy_slack) {
  const HostToTarget& ht = target.host_to_target;
  const ImageGradF& image = target.frame->images[0];
  // DSO's projectPoint bounds: 1.1 px from the left/top, 3 px from the right/bottom.
  const float max_u = static_cast<float>(image.width() - 3);
  const float max_v = static_cast<float>(image.height() - 3);
  // The pattern as the lanes of one vector (pattern_lanes.h), the image read lane by lane.
  using lanes::F8;
  const lanes::PatternPoints p =
      lanes::TransformPattern(ht.rki, ht.t, point.u(), point.v(), idepth);
  if (!lanes::AllLanes(p.z > 0.0f)) return {};
  const F8 inv_z = 1.0f / p.z;
  const F8 un = p.x * inv_z;
  const F8 vn = p.y * inv_z;
  const F8 ku = ht.fx * un + ht.cx;
  const F8 kv = ht.fy * vn + ht.cy;
  if (!lanes::AllLanes((ku > 1.1f) & (kv > 1.1f) & (ku < max_u) & (kv < max_v))) return {};
  F8 intensity, gx, gy;
  for (int k = 0; k < kPatternSize; ++k) {
    float hit[3];
    SampleBilinear(image, ku[k], kv[k], hit);
    intensity[k] = hit[0];
    gx[k] = hit[1];
    gy[k] = hit[2];
  }
  const F8 weight = lanes::Load(point.weights());
  const F8 r = intensity - (ht.a * lanes::Load(point.color()) + ht.b);
  const F8 hw = lanes::HuberWeights(r);
  const F8 w2_hw = weight * weight * hw;
  // ∂(ku, kv)/∂ρ = f (t_xy − π_n t_z) / z.
  const F8 j =
      (gx * ht.fx * (ht.t.x() - un * ht.t.z()) + gy * ht.fy * (ht.t.y() - vn * ht.t.z())) * inv_z;
  TargetLinearization out;
  out.energy = lanes::LaneSum(w2_hw * r * r * (2.0f - hw));
  out.h = lanes::LaneSum(w2_hw * j * j);
  out.g = lanes::LaneSum(w2_hw * r * j);
  out.state = out.energy > target.energy_threshold ? ImmatureResidualState::kOutlier
                                                   : ImmatureResidualState::kInlier;
  out.energy = std::min(out.energy, target.energy_threshold * energy_slack);
  return out;
}

}  // namespace

std::optional<ActivationResult> OptimizeImmaturePoint(const ImmaturePoint& point,
                                                      std::span<const ActivationTarget> targets,
                                                      const ActivationOptions& options,
                                                      ActivationFailure* failure) {
  const auto fail = [&](ActivationFailure why) -> std::optional<ActivationResult> {
    if (failure != nullptr) *failure = why;
    return std::nullopt;
  };
  const std::size_t n = targets.size();
  for (const ActivationTarget& t : targets) MGSO_CHECK(t.frame != nullptr, "null target frame");

  // Accepted per-target state and energy; a target that left the image stays out and keeps
  // its last accepted energy (DSO's state_state / state_energy).
  std::vector<ImmatureResidualState> states(n, ImmatureResidualState::kInlier);
  std::vector<float> energies(n, 0.0f);
  std::vector<ImmatureResidualState> new_states(n);
  std::vector<float> new_energies(n);

  struct Sums {
    float energy = 0.0f;
    float h = 0.0f;
    float g = 0.0f;
  };
  const auto linearize = [&](float idepth, float slack) {
    Sums sums;
    for (std::size_t i = 0; i < n; ++i) {
      if (states[i] == ImmatureResidualState::kOob) {
        new_states[i] = ImmatureResidualState::kOob;
        new_energies[i] = energies[i];
      } else {
        const TargetLinearization l = LinearizeTarget(point, targets[i], idepth, slack);
        new_states[i] = l.state;
        // Like DSO, a target that leaves the image adds its last energy but no H or g (DSO
        // also kept the H and g of the pattern pixels before the one that left).
        new_energies[i] = l.state == ImmatureResidualState::kOob ? energies[i] : l.energy;
        sums.h += l.h;
        sums.g += l.g;
      }
      sums.energy += new_energies[i];
    }
    return sums;
  };

  if (!point.valid() || !point.bounded()) return fail(ActivationFailure::kWeak);
  float idepth = 0.5f * (point.idepth_min() + point.idepth_max());
  Sums last = linearize(idepth, options.first_outlier_slack);
  states = new_states;
  energies = new_energies;
  if (!std::isfinite(last.energy) || !(last.h >= options.min_hessian)) {
    return fail(ActivationFailure::kWeak);
  }

  float lambda = options.initial_lambda;
  for (int it = 0; it < options.iterations; ++it) {
    const float step = last.g / (last.h * (1.0f + lambda));
    const float candidate = idepth - step;
    const Sums next = linearize(candidate, 1.0f);
    if (!std::isfinite(next.energy) || !(next.h >= options.min_hessian)) {
      return fail(ActivationFailure::kWeak);
    }
    if (next.energy < last.energy) {
      idepth = candidate;
      last = next;
      states = new_states;
      energies = new_energies;
      lambda *= 0.5f;
    } else {
      lambda *= 5.0f;
    }
    if (std::abs(step) < options.convergence * idepth) break;
  }
  if (!std::isfinite(idepth)) return fail(ActivationFailure::kNoInliers);

  ActivationResult result;
  result.idepth = idepth;
  result.hessian = last.h;
  result.energy = last.energy;
  result.num_inliers =
      static_cast<int>(std::count(states.begin(), states.end(), ImmatureResidualState::kInlier));
  result.states = std::move(states);
  if (result.num_inliers < options.min_inliers) return fail(ActivationFailure::kNoInliers);
  return result;
}

}  // namespace mgso::odometry
