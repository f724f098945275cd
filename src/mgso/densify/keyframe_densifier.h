#pragma once
// The MGSO point cloud of every keyframe (paper, SLAM module), as the odometry's
// KeyframePointExtension: the odometry's own points, plus extra points (ExtraPointTracker),
// plus Delaunay interpolation of the flat regions between all of them (DelaunayFill).
//
// Modes (the paper's ablation, option points.mode):
//   dso    the odometry's points only (active and marginalized);
//   extra  plus the extra points;
//   full   plus the interpolated points (the default, the paper's system).
// points.keep_fraction < 1 keeps that fraction of each keyframe's points (all sources),
// chosen by a hash of the pixel, so that a point is kept or not in every event alike; the
// paper's "halved" ablation is mode dso with keep_fraction 0.5.
//
// Every point is expressed in its host keyframe (pixel, inverse depth): it moves with the
// host when the window optimization or marginalization updates the host's pose. The
// interpolation runs when a keyframe's points are emitted (each window update and the
// final event), over the points it has at that moment.
//
// Owned by the odometry's PointStage and run on its thread (KeyframePointExtension).

#include <cstdint>
#include <map>
#include <string>

#include "mgso/densify/delaunay_fill.h"
#include "mgso/densify/extra_points.h"
#include "mgso/odometry/back_end/keyframe_point_extension.h"
#include "mgso/odometry/odometry_options.h"

namespace mgso::densify {

enum class PointMode { kDso, kExtra, kFull };

struct PointCloudOptions {
  std::string mode = "full";   // dso | extra | full
  double keep_fraction = 1.0;  // (0, 1]
  std::uint64_t seed = 7;      // of the keep_fraction hash
  // A window update re-triangulates a keyframe only when this fraction of its vertices
  // (tracked and extra pixels) changed since its last triangulation; otherwise it re-sends
  // the previous interpolated points. The final event always re-triangulates. 0: always.
  double interpolation_refresh = 0.1;
  ExtraPointOptions extra;
  DelaunayFillOptions delaunay;

  template <typename V>
  void VisitFields(V&& v) {
    v("mode", mode);
    v("keep_fraction", keep_fraction);
    v("seed", seed);
    v("interpolation_refresh", interpolation_refresh);
    v("extra", extra);
    v("delaunay", delaunay);
  }
  // Throws InputError naming "points.<field>".
  void Validate() const;
  PointMode Mode() const;  // Validate first
};

class KeyframeDensifier final : public odometry::KeyframePointExtension {
 public:
  KeyframeDensifier(const PointCloudOptions& options, const odometry::OdometryOptions& odometry);

  void OnFrame(std::span<const odometry::KeyframeView> window, const odometry::PreparedFrame& frame,
               const SE3d& cam_from_world, const odometry::AffineBrightness& brightness) override;
  void OnKeyframe(std::span<const odometry::KeyframeView> window,
                  std::span<const Vec2f> taken) override;
  void FinalizeKeyframe(std::span<const odometry::KeyframeView> window, int slot) override;
  void AddPoints(const odometry::KeyframeView& keyframe, bool final,
                 std::vector<odometry::KeyframePoint>* points) override;
  void Forget(int keyframe_id) override {
    extra_.Forget(keyframe_id);
    interpolations_.erase(keyframe_id);
  }

  // Throttled: window updates re-send a keyframe's last interpolation however much its
  // vertices changed (the final event still re-triangulates).
  void SetThrottled(bool throttled) override { throttled_ = throttled; }

  const ExtraPointTracker& extra() const { return extra_; }

 private:
  void AddExtraPoints(const odometry::KeyframeView& keyframe,
                      std::vector<odometry::KeyframePoint>* points) const;
  void AddInterpolatedPoints(const odometry::KeyframeView& keyframe, bool final,
                             std::vector<odometry::KeyframePoint>* points);
  void KeepFraction(std::vector<odometry::KeyframePoint>* points) const;

  // The last triangulation of a keyframe in the window: its vertices' pixel keys (sorted)
  // and the points it interpolated.
  struct Interpolation {
    std::vector<std::uint64_t> vertices;
    std::vector<odometry::KeyframePoint> points;
  };

  PointCloudOptions options_;
  PointMode mode_;
  ExtraPointTracker extra_;
  std::map<int, Interpolation> interpolations_;  // by keyframe id
  bool throttled_ = false;
};

}  // namespace mgso::densify
