#include "mgso/densify/keyframe_densifier.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "mgso/util/options.h"
#include "mgso/util/random.h"

namespace mgso::densify {

using odometry::KeyframePoint;

namespace {

std::uint64_t KeyOf(const KeyframePoint& p) {
  return (static_cast<std::uint64_t>(std::bit_cast<std::uint32_t>(p.u)) << 32) |
         std::bit_cast<std::uint32_t>(p.v);
}

// |a Δ b| / |b| for sorted key lists.
double ChangedFraction(const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b) {
  std::size_t i = 0, j = 0, changed = 0;
  while (i < a.size() || j < b.size()) {
    if (j == b.size() || (i < a.size() && a[i] < b[j])) {
      ++changed;
      ++i;
    } else if (i == a.size() || b[j] < a[i]) {
      ++changed;
      ++j;
    } else {
      ++i;
      ++j;
    }
  }
  return static_cast<double>(changed) / static_cast<double>(std::max<std::size_t>(b.size(), 1));
}

}  // namespace

void PointCloudOptions::Validate() const {
  Require(mode == "dso" || mode == "extra" || mode == "full", "points.mode",
          "must be dso, extra or full");
  Require(std::isfinite(keep_fraction) && keep_fraction > 0.0 && keep_fraction <= 1.0,
          "points.keep_fraction", "must be in (0, 1]");
  Require(std::isfinite(interpolation_refresh) && interpolation_refresh >= 0.0 &&
              interpolation_refresh <= 1.0,
          "points.interpolation_refresh", "must be in [0, 1]");
  extra.Validate();
  delaunay.Validate();
}

PointMode PointCloudOptions::Mode() const {
  if (mode == "dso") return PointMode::kDso;
  if (mode == "extra") return PointMode::kExtra;
  return PointMode::kFull;
}

KeyframeDensifier::KeyframeDensifier(const PointCloudOptions& options,
                                     const odometry::OdometryOptions& odometry)
    : options_(options), mode_(options.Mode()), extra_(options.extra, odometry) {
  options_.Validate();
}

void KeyframeDensifier::OnFrame(std::span<const odometry::KeyframeView> window,
                                const odometry::PreparedFrame& frame, const SE3d& cam_from_world,
                                const odometry::AffineBrightness& brightness) {
  if (mode_ == PointMode::kDso) return;
  extra_.Trace(window, frame, cam_from_world, brightness);
}

void KeyframeDensifier::OnKeyframe(std::span<const odometry::KeyframeView> window,
                                   std::span<const Vec2f> taken) {
  if (mode_ == PointMode::kDso) return;
  extra_.FitConverged(window);
  extra_.Select(window.back(), taken);
}

void KeyframeDensifier::FinalizeKeyframe(std::span<const odometry::KeyframeView> window, int slot) {
  if (mode_ == PointMode::kDso) return;
  extra_.Finalize(window, slot);
}

void KeyframeDensifier::AddPoints(const odometry::KeyframeView& keyframe, bool final,
                                  std::vector<KeyframePoint>* points) {
  if (mode_ != PointMode::kDso) AddExtraPoints(keyframe, points);
  if (mode_ == PointMode::kFull) AddInterpolatedPoints(keyframe, final, points);
  if (options_.keep_fraction < 1.0) KeepFraction(points);
}

void KeyframeDensifier::AddExtraPoints(const odometry::KeyframeView& keyframe,
                                       std::vector<KeyframePoint>* points) const {
  for (const ExtraPoint& e : extra_.PointsOf(keyframe.id)) {
    KeyframePoint p;
    p.u = e.u;
    p.v = e.v;
    p.idepth = e.idepth;
    p.idepth_hessian = e.idepth_hessian;
    p.confidence = e.idepth_hessian;
    p.rgb = odometry::PointColour(keyframe.frame->rgb, e.u, e.v);
    p.source = KeyframePoint::Source::kExtra;
    points->push_back(p);
  }
}

void KeyframeDensifier::AddInterpolatedPoints(const odometry::KeyframeView& keyframe, bool final,
                                              std::vector<KeyframePoint>* points) {
  std::vector<std::uint64_t> keys;
  keys.reserve(points->size());
  for (const KeyframePoint& p : *points) keys.push_back(KeyOf(p));
  std::sort(keys.begin(), keys.end());
  auto cached = interpolations_.find(keyframe.id);
  if (!final && cached != interpolations_.end() &&
      (throttled_ ||
       ChangedFraction(keys, cached->second.vertices) <= options_.interpolation_refresh)) {
    points->insert(points->end(), cached->second.points.begin(), cached->second.points.end());
    return;
  }
  std::vector<DepthPixel> vertices;
  vertices.reserve(points->size());
  for (const KeyframePoint& p : *points) vertices.push_back({p.u, p.v, p.idepth});
  const std::vector<InterpolatedPoint> filled =
      DelaunayFill(vertices, keyframe.frame->pyramid.images[0], options_.delaunay);
  const std::size_t first = points->size();
  points->reserve(points->size() + filled.size());
  for (const InterpolatedPoint& f : filled) {
    KeyframePoint p;
    p.u = f.u;
    p.v = f.v;
    p.idepth = f.idepth;
    p.confidence = f.confidence;
    p.rgb = odometry::PointColour(keyframe.frame->rgb, f.u, f.v);
    p.source = KeyframePoint::Source::kInterpolated;
    points->push_back(p);
  }
  if (!final) {
    interpolations_[keyframe.id] = {
        std::move(keys), std::vector<KeyframePoint>(points->begin() + first, points->end())};
  }
}

void KeyframeDensifier::KeepFraction(std::vector<KeyframePoint>* points) const {
  // A point's fate depends only on its pixel (and the seed), not on its index, so that the
  // same point is kept in every event that carries it.
  const auto threshold = static_cast<std::uint64_t>(std::ldexp(options_.keep_fraction, 64));
  std::erase_if(*points, [&](const KeyframePoint& p) {
    return Mix64(KeyOf(p) ^ Mix64(options_.seed)) >= threshold;
  });
}

}  // namespace mgso::densify
