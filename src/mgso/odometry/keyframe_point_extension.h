#pragma once
// The hook through which points that never enter the pose estimation join the keyframes'
// point clouds (MGSO's extra and interpolated points, module densify). The odometry stays
// the DSO method: an extension only reads the window (poses, frames, the tracking
// candidates) and adds points to what the events carry; nothing it does feeds back into
// tracking or the window optimization, so a run's trajectory is the same with or without
// one.
//
// Owned by the LocalMapper and called on its thread (the window optimization thread, or
// the tracking thread in deterministic mode), in this order per segment:
//   OnFrame for tracked frames (keyframes too, before they are inserted; a mapper that
//   falls behind skips it for non-keyframes, which have no say in the poses),
//   OnKeyframe after each keyframe's window optimization,
//   FinalizeKeyframe when a keyframe leaves the window (marginalization, end of segment),
//   then AddPoints for its final event and Forget.
// `window` is oldest first; the keyframes' poses are the window's current estimates.

#include <span>
#include <vector>

#include "mgso/geometry/se3.h"
#include "mgso/odometry/affine_brightness.h"
#include "mgso/odometry/frame.h"
#include "mgso/odometry/immature_point.h"
#include "mgso/odometry/odometry_events.h"
#include "mgso/odometry/window.h"

namespace mgso::odometry {

class KeyframePointExtension {
 public:
  virtual ~KeyframePointExtension() = default;

  // A tracked frame at its pose, with its affine brightness.
  virtual void OnFrame(std::span<Keyframe* const> window, const PreparedFrame& frame,
                       const SE3d& cam_from_world, const AffineBrightness& brightness) = 0;
  // The newest keyframe (window.back()) has been optimized; `tracking_candidates` are the
  // pixels the odometry selected in it for its own points.
  virtual void OnKeyframe(std::span<Keyframe* const> window,
                          std::span<const ImmaturePoint> tracking_candidates) = 0;
  // window[slot] leaves the window; its pose and the others' are final for it.
  virtual void FinalizeKeyframe(std::span<Keyframe* const> window, int slot) = 0;
  // Appends points to `points`, which holds the keyframe's tracked points (the same
  // keyframe, in host pixel coordinates), and may drop some (subsampling). `final`: for the
  // keyframe's final event (after FinalizeKeyframe); otherwise for a keyframe or window
  // update event, where an extension may reuse work from earlier emissions.
  virtual void AddPoints(const Keyframe& keyframe, bool final,
                         std::vector<KeyframePoint>* points) = 0;
  // The keyframe is gone (after its final event).
  virtual void Forget(int keyframe_id) = 0;
  // Load shedding (the back end is behind): while throttled, an extension does only what
  // the events cannot do without (a new keyframe's first points, the final points) and
  // re-sends earlier work for window updates. OnFrame is not called meanwhile.
  virtual void SetThrottled(bool /*throttled*/) {}
};

}  // namespace mgso::odometry
