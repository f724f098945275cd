#pragma once
// The hook through which points that never enter the pose estimation join the keyframes'
// point clouds (MGSO's extra and interpolated points, module densify). The odometry stays
// the DSO method: an extension only reads the window (poses, frames, the tracking
// candidates) and adds points to what the events carry; nothing it does feeds back into
// tracking or the window optimization, so a run's trajectory is the same with or without
// one.
//
// The WindowBackEnd owns the extension through its PointStage (point_stage.h), which calls it
// in this order per segment, on the back end's thread or, in the threaded odometry, on a
// thread of its own that never holds up the window:
//   OnFrame for tracked frames (keyframes too, before they are inserted; skipped while the
//   system sheds load and, in real time, while the stage is behind),
//   OnKeyframe after each keyframe's window optimization,
//   AddPoints for the keyframe and window-update events,
//   FinalizeKeyframe when a keyframe leaves the window (marginalization, end of segment),
//   then AddPoints for its final event and Forget.
// `window` is oldest first: value snapshots (KeyframeView) of the window's keyframes with
// their estimates at the moment the odometry made the call.

#include <memory>
#include <span>
#include <vector>

#include "mgso/geometry/se3.h"
#include "mgso/odometry/affine_brightness.h"
#include "mgso/odometry/back_end/immature_point.h"
#include "mgso/odometry/back_end/window.h"
#include "mgso/odometry/front_end/frame.h"
#include "mgso/odometry/odometry_events.h"

namespace mgso::odometry {

// What an extension sees of a window keyframe: a snapshot, so that it may be used later on
// another thread while the window moves on.
struct KeyframeView {
  int id = 0;        // keyframe id
  int frame_id = 0;  // input frame index
  std::shared_ptr<const PreparedFrame> frame;
  SE3d cam_from_world;
  AffineBrightness brightness;

  SE3d world_from_cam() const { return cam_from_world.Inverse(); }
  double exposure() const { return frame->exposure; }
};
KeyframeView ViewOf(const Keyframe& keyframe);

class KeyframePointExtension {
 public:
  virtual ~KeyframePointExtension() = default;

  // A tracked frame at its pose, with its affine brightness.
  virtual void OnFrame(std::span<const KeyframeView> window, const PreparedFrame& frame,
                       const SE3d& cam_from_world, const AffineBrightness& brightness) = 0;
  // The newest keyframe (window.back()) has been optimized; `taken` are the pixels the
  // odometry uses in it (its tracking candidates and its own points).
  virtual void OnKeyframe(std::span<const KeyframeView> window, std::span<const Vec2f> taken) = 0;
  // window[slot] leaves the window; its pose and the others' are final for it.
  virtual void FinalizeKeyframe(std::span<const KeyframeView> window, int slot) = 0;
  // Appends points to `points`, which holds the keyframe's tracked points (the same
  // keyframe, in host pixel coordinates), and may drop some (subsampling). `final`: for the
  // keyframe's final event (after FinalizeKeyframe); otherwise for a keyframe or window
  // update event, where an extension may reuse work from earlier emissions.
  virtual void AddPoints(const KeyframeView& keyframe, bool final,
                         std::vector<KeyframePoint>* points) = 0;
  // The keyframe is gone (after its final event).
  virtual void Forget(int keyframe_id) = 0;
  // Load shedding: while throttled, an extension does only what the events cannot do
  // without (a new keyframe's first points, the final points) and re-sends earlier work for
  // window updates. OnFrame is not called meanwhile.
  virtual void SetThrottled(bool /*throttled*/) {}
};

}  // namespace mgso::odometry
