#pragma once
// MGSO's extra points (paper, SLAM module: "additional tracked pixels not used for pose
// estimation"): per keyframe, pixels selected at a higher density than tracking uses, whose
// depth comes from the odometry without entering its pose estimation.
//
// Method:
// - Selection. When a keyframe enters the window, DSO's pixel selector (its own instance,
//   so the odometry's selection is untouched) picks density_factor × the odometry's
//   immature_density pixels; pixels the odometry already took (its tracking candidates and
//   the keyframe's own points) are left out.
// - Tracing. Every later tracked frame searches each candidate along its epipolar segment
//   (DSO's immature-point trace, odometry::ImmaturePoint::TraceOn), narrowing the inverse
//   depth interval. Candidates whose trace fails (outlier, or out of bounds before they
//   converged) are dropped, as DSO drops its candidates.
// - Fitting. After each window optimization, candidates that converged (DSO's activation
//   test: interval under max_pixel_interval pixels, quality above min_quality) get a
//   depth-only Gauss-Newton fit against the window's other keyframes
//   (odometry::OptimizeImmaturePoint, as DSO's activation); at least min_inliers targets must
//   agree. When the host leaves the window, every fitted or converged candidate is fitted
//   again against the final window poses, so the depth the keyframe leaves behind uses all
//   the baseline it had. Points are stored in the host (pixel, inverse depth), so they move
//   with the host whenever the window optimization moves it.
// None of this writes to the odometry: the trajectory is the same with or without extras.
//
// Owned by the thread that runs the odometry's mapper (see KeyframePointExtension).

#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include "mgso/odometry/back_end/immature_point.h"
#include "mgso/odometry/back_end/keyframe_point_extension.h"
#include "mgso/odometry/back_end/window.h"
#include "mgso/odometry/front_end/pixel_selector.h"
#include "mgso/odometry/odometry_options.h"

namespace mgso::densify {

struct ExtraPointOptions {
  // Pixels selected per keyframe, as a multiple of odometry.immature_density (1500: 6000
  // pixels at 4, of which the ~1500 tracking candidates are left out). The paper asks for
  // 3–5× the tracking density.
  double density_factor = 4.0;
  // Convergence before a fit (DSO's activation test, odometry::CanActivate).
  float max_pixel_interval = 8.0f;
  float min_quality = 3.0f;
  // Keyframes that must see the point as an inlier for its fit to count (DSO activates
  // with 1; 2 rejects depths that only one view supports).
  int min_inliers = 2;
  // Trace only the candidates of the newest this many keyframes of the window (0: all, as
  // DSO traces its candidates). Candidates that have not converged after a few keyframes
  // rarely do; the final fit still uses the whole window.
  int trace_keyframes = 0;

  template <typename V>
  void VisitFields(V&& v) {
    v("density_factor", density_factor);
    v("max_pixel_interval", max_pixel_interval);
    v("min_quality", min_quality);
    v("min_inliers", min_inliers);
    v("trace_keyframes", trace_keyframes);
  }
  // Throws InputError naming "points.extra.<field>".
  void Validate() const;
};

// A fitted extra point in its host keyframe.
struct ExtraPoint {
  float u = 0;
  float v = 0;
  float idepth = 0;
  float idepth_hessian = 0;
};

// Counts over the tracker's life, for logs and the bench.
struct ExtraPointStats {
  std::int64_t selected = 0;     // candidates created
  std::int64_t traces = 0;       // TraceOn calls
  std::int64_t fits = 0;         // OptimizeImmaturePoint calls
  std::int64_t failed_fits = 0;  // fits rejected (weak, too few inliers, bad depth)
  std::int64_t dropped = 0;      // candidates removed before a fit
  std::int64_t finalized = 0;    // extra points handed over at the hosts' marginalization
};

class ExtraPointTracker {
 public:
  ExtraPointTracker(const ExtraPointOptions& options, const odometry::OdometryOptions& odometry);

  // New candidates in `keyframe` (the newest of the window), leaving out the pixels in
  // `taken` (those the odometry uses: its candidates and the keyframe's own points).
  void Select(const odometry::KeyframeView& keyframe, std::span<const Vec2f> taken);
  // Traces every host's candidates on a tracked frame.
  void Trace(std::span<const odometry::KeyframeView> window, const odometry::PreparedFrame& frame,
             const SE3d& cam_from_world, const odometry::AffineBrightness& brightness);
  // Fits the converged, not yet fitted candidates of every host against the window.
  void FitConverged(std::span<const odometry::KeyframeView> window);
  // window[slot] leaves: fits all its fitted or converged candidates again (final poses).
  void Finalize(std::span<const odometry::KeyframeView> window, int slot);
  void Forget(int keyframe_id) { hosts_.erase(keyframe_id); }

  // The fitted points of a keyframe (empty for an unknown id).
  std::vector<ExtraPoint> PointsOf(int keyframe_id) const;
  int num_candidates(int keyframe_id) const;
  const ExtraPointStats& stats() const { return stats_; }

 private:
  struct Candidate {
    odometry::ImmaturePoint point;
    ExtraPoint fit{};  // valid when fitted
    bool fitted = false;
    bool drop = false;  // marked for removal by FitHost
  };
  // Fits candidates[i] for which `wanted` holds against the window except the host; a
  // failed fit drops the candidate unless it only lacked information (kWeak) and had a fit.
  template <class Wanted>
  void FitHost(std::span<const odometry::KeyframeView> window, int slot, Wanted wanted);

  ExtraPointOptions options_;
  odometry::OdometryOptions odometry_;
  odometry::PixelSelector selector_;
  std::map<int, std::vector<Candidate>> hosts_;  // by keyframe id
  ExtraPointStats stats_;
};

}  // namespace mgso::densify
