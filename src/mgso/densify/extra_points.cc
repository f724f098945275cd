#include "mgso/densify/extra_points.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "mgso/util/options.h"

namespace mgso::densify {
namespace {

using odometry::ActivationTarget;
using odometry::HostToTarget;
using odometry::ImmaturePoint;
using odometry::KeyframeView;
using odometry::TraceStatus;

std::uint64_t PixelKey(int x, int y) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(y)) << 32) |
         static_cast<std::uint32_t>(x);
}

std::uint64_t PixelKey(float u, float v) {
  return PixelKey(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)));
}

HostToTarget PairOf(const KeyframeView& host, const SE3d& target_from_world, double target_exposure,
                    const odometry::AffineBrightness& target_brightness) {
  return HostToTarget::Make(target_from_world * host.world_from_cam(),
                            host.frame->pyramid.cameras[0],
                            odometry::RelativeBrightness(host.exposure(), target_exposure,
                                                         host.brightness, target_brightness));
}

// The window's other keyframes as fit targets of window[slot].
std::vector<ActivationTarget> TargetsOf(std::span<const KeyframeView> window, int slot) {
  const KeyframeView& host = window[slot];
  std::vector<ActivationTarget> targets;
  for (int t = 0; t < static_cast<int>(window.size()); ++t) {
    if (t == slot) continue;
    const KeyframeView& target = window[t];
    ActivationTarget a;
    a.frame = &target.frame->pyramid;
    a.host_to_target = PairOf(host, target.cam_from_world, target.exposure(), target.brightness);
    targets.push_back(a);
  }
  return targets;
}

}  // namespace

void ExtraPointOptions::Validate() const {
  Require(std::isfinite(density_factor) && density_factor > 0.0 && density_factor <= 20.0,
          "points.extra.density_factor", "must be in (0, 20]");
  Require(std::isfinite(max_pixel_interval) && max_pixel_interval > 0.0f,
          "points.extra.max_pixel_interval", "must be positive");
  Require(std::isfinite(min_quality) && min_quality >= 1.0f, "points.extra.min_quality",
          "must be at least 1");
  Require(min_inliers >= 1, "points.extra.min_inliers", "must be at least 1");
  Require(trace_keyframes >= 0, "points.extra.trace_keyframes", "must be 0 (all) or positive");
}

ExtraPointTracker::ExtraPointTracker(const ExtraPointOptions& options,
                                     const odometry::OdometryOptions& odometry)
    : options_(options), odometry_(odometry), selector_(odometry.selection) {
  options_.Validate();
}

void ExtraPointTracker::Select(const KeyframeView& keyframe, std::span<const Vec2f> taken_pixels) {
  std::unordered_set<std::uint64_t> taken;
  taken.reserve(taken_pixels.size());
  for (const Vec2f& p : taken_pixels) taken.insert(PixelKey(p.x(), p.y()));

  const odometry::FramePyramid& pyramid = keyframe.frame->pyramid;
  const int target =
      static_cast<int>(std::lround(options_.density_factor * odometry_.immature_density));
  std::vector<Candidate>& candidates = hosts_[keyframe.id];
  candidates.clear();
  for (const odometry::SelectedPixel& pixel : selector_.Select(pyramid, target)) {
    if (taken.contains(PixelKey(pixel.x, pixel.y))) continue;
    Candidate c{ImmaturePoint(pyramid, pixel)};
    if (c.point.valid()) candidates.push_back(std::move(c));
  }
  stats_.selected += static_cast<std::int64_t>(candidates.size());
}

void ExtraPointTracker::Trace(std::span<const KeyframeView> window,
                              const odometry::PreparedFrame& frame, const SE3d& cam_from_world,
                              const odometry::AffineBrightness& brightness) {
  const int n = static_cast<int>(window.size());
  const int first = options_.trace_keyframes > 0 ? std::max(0, n - options_.trace_keyframes) : 0;
  for (const KeyframeView& host : window.subspan(static_cast<std::size_t>(first))) {
    auto it = hosts_.find(host.id);
    if (it == hosts_.end()) continue;
    const HostToTarget pair = PairOf(host, cam_from_world, frame.exposure, brightness);
    std::vector<Candidate>& candidates = it->second;
    for (Candidate& c : candidates) {
      // Out of bounds is final; a fitted point keeps its fit without further traces (its
      // depth is refined once more against the final window, Finalize).
      if (c.fitted || c.point.last_status() == TraceStatus::kOob) continue;
      c.point.TraceOn(frame.pyramid, pair, odometry_.trace);
      ++stats_.traces;
    }
    // DSO drops candidates whose trace failed; fitted ones keep their depth.
    const std::size_t before = candidates.size();
    std::erase_if(candidates, [](const Candidate& c) {
      if (c.fitted) return false;
      const TraceStatus s = c.point.last_status();
      return s == TraceStatus::kOutlier || (s == TraceStatus::kOob && !c.point.bounded());
    });
    stats_.dropped += static_cast<std::int64_t>(before - candidates.size());
  }
}

template <class Wanted>
void ExtraPointTracker::FitHost(std::span<const KeyframeView> window, int slot, Wanted wanted) {
  auto it = hosts_.find(window[slot].id);
  // Fewer targets than the inliers a fit needs: wait for the window to grow (a segment's
  // first keyframes), rather than reject every candidate.
  if (it == hosts_.end() || static_cast<int>(window.size()) - 1 < options_.min_inliers) return;
  const std::vector<ActivationTarget> targets = TargetsOf(window, slot);
  std::vector<Candidate>& candidates = it->second;
  for (Candidate& c : candidates) {
    if (!wanted(c)) continue;
    ++stats_.fits;
    odometry::ActivationFailure failure = odometry::ActivationFailure::kWeak;
    const auto result =
        odometry::OptimizeImmaturePoint(c.point, targets, odometry_.activation, &failure);
    const bool good = result && result->num_inliers >= options_.min_inliers &&
                      std::isfinite(result->idepth) && result->idepth > 0.0f;
    if (good) {
      c.fit = {c.point.u(), c.point.v(), result->idepth, result->hessian};
      c.fitted = true;
      continue;
    }
    ++stats_.failed_fits;
    // Too little information (kWeak) keeps the candidate (and an earlier fit) for a later
    // window, as DSO keeps weak candidates; disagreement with the window drops it.
    const bool weak = !result && failure == odometry::ActivationFailure::kWeak;
    if (!weak) c.drop = true;
  }
  std::erase_if(candidates, [](const Candidate& c) { return c.drop; });
}

void ExtraPointTracker::FitConverged(std::span<const KeyframeView> window) {
  const auto converged = [&](const Candidate& c) {
    return !c.fitted &&
           odometry::CanActivate(c.point, options_.max_pixel_interval, options_.min_quality);
  };
  for (int s = 0; s < static_cast<int>(window.size()); ++s) FitHost(window, s, converged);
}

void ExtraPointTracker::Finalize(std::span<const KeyframeView> window, int slot) {
  FitHost(window, slot, [&](const Candidate& c) {
    return c.fitted ||
           odometry::CanActivate(c.point, options_.max_pixel_interval, options_.min_quality);
  });
  auto it = hosts_.find(window[slot].id);
  if (it == hosts_.end()) return;
  for (const Candidate& c : it->second) stats_.finalized += c.fitted ? 1 : 0;
}

std::vector<ExtraPoint> ExtraPointTracker::PointsOf(int keyframe_id) const {
  std::vector<ExtraPoint> points;
  auto it = hosts_.find(keyframe_id);
  if (it == hosts_.end()) return points;
  for (const Candidate& c : it->second) {
    if (c.fitted) points.push_back(c.fit);
  }
  return points;
}

int ExtraPointTracker::num_candidates(int keyframe_id) const {
  auto it = hosts_.find(keyframe_id);
  return it == hosts_.end() ? 0 : static_cast<int>(it->second.size());
}

}  // namespace mgso::densify
