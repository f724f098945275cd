#pragma once
// Monocular visual odometry: the DSO method end to end (DSO's FullSystem). Every frame is
// tracked against the newest keyframe; keyframes enter a sliding window optimized by
// photometric bundle adjustment; candidate points are traced along epipolar lines in every
// frame and activated into the window; points and keyframes leave it by marginalization.
//
// Per frame (AddFrame): initialization (until the initializer has a baseline), then
// tracking with the motion hypotheses, then either a non-keyframe (trace candidates) or a
// keyframe (trace, choose keyframes to marginalize, insert, activate candidates,
// optimize, set the new tracking reference, remove or marginalize points, select new
// candidates, marginalize keyframes). Tracking loss or a failed initialization starts a new
// segment with a new initializer, instead of stopping as DSO does.
//
// Thread ownership: AddFrame, Finish and the accessors belong to the caller's (tracking)
// thread, which owns the FrameTracker. The WindowBackEnd (window, points, prior) belongs to
// the back-end thread when threaded, and is called inside AddFrame otherwise. They exchange
// only BackEndInput (tracker → back end, bounded queue) and BackEndOutput (back end → tracker:
// events and new tracking references) values.

#include <memory>
#include <string>
#include <vector>

#include "mgso/odometry/back_end/window_back_end.h"
#include "mgso/odometry/front_end/frame_tracker.h"
#include "mgso/odometry/odometry_events.h"
#include "mgso/odometry/odometry_options.h"
#include "mgso/util/timer.h"

namespace mgso::odometry {

struct TrajectoryEntry {
  int frame_id = 0;
  double timestamp = 0.0;
  int segment = 0;
  bool is_keyframe = false;
  SE3d world_from_cam;
  // A keyframe's from the window (final), a frame's from its tracking; see FrameBrightness.
  FrameBrightness brightness;
};

struct OdometryStats {
  int frames = 0;
  int tracked_frames = 0;
  int keyframes = 0;
  int segments = 0;  // 1 + reinitializations
  int lost = 0;      // tracking losses
  int failed_initializations = 0;
  int active_points = 0;  // in the window now
  int window_size = 0;
};

// What the threaded back end left out to keep up (Odometry::Worker).
struct BackEndStats {
  int demoted_keyframes = 0;      // asked for while newer frames waited (DSO's catch-up)
  int skipped_traces = 0;         // non-keyframes not traced (more than 3 frames behind)
  int throttled_frames = 0;       // processed without the optional densification
  int reduced_budget_frames = 0;  // processed with a reduced window point budget
  // The densification's thread (point_stage.h), real time: extra-point traces left out and
  // events completed throttled because it was behind.
  int skipped_point_traces = 0;
  int throttled_point_events = 0;
  // Now: the densification's thread is behind, skipping traces (PointStageStats::behind).
  bool densification_behind = false;
  double points_cpu_s = 0.0;  // CPU time of the densification's thread (after Finish)
  double cpu_s = 0.0;         // CPU time of the back-end thread (known after Finish)
  // The tracker waited for a keyframe's reference (wait_for_keyframe_flow_score).
  int stale_reference_waits = 0;
  double stale_reference_wait_s = 0.0;
  // A new segment's next frame waited for its first reference (wait_for_first_reference).
  int first_reference_waits = 0;
  double first_reference_wait_s = 0.0;
};

class Odometry {
 public:
  // threaded: the window optimization runs in its own thread and hands new tracking
  // references over without the tracker waiting, and the extension runs on a thread of its
  // own after it (point_stage.h); otherwise everything runs inside AddFrame, in order, and
  // results repeat bit for bit.
  // `extension` (optional): MGSO's densification of the keyframes' point clouds, owned by
  // the back end (see KeyframePointExtension); it does not change the trajectory.
  // `realtime` (threaded only): frames arrive at the camera's rate, and the back end
  // catches up by DSO's rule (only the newest frame becomes a keyframe; see Worker).
  Odometry(const OdometryOptions& options, PhotometricMode mode, bool threaded = false,
           std::unique_ptr<KeyframePointExtension> extension = nullptr, bool realtime = false);
  ~Odometry();
  Odometry(const Odometry&) = delete;
  Odometry& operator=(const Odometry&) = delete;

  // Processes the next input frame (tracking thread); appends what happened to `events`
  // (in threaded mode, with the back end's events that arrived meanwhile).
  void AddFrame(std::shared_ptr<const PreparedFrame> frame, std::vector<OdometryEvent>* events);
  // Waits for the back end to finish its queue, then emits final events for the keyframes
  // still in the window.
  void Finish(std::vector<OdometryEvent>* events);

  // Every tracked frame with its final pose: its keyframe's latest pose times the frame's
  // pose relative to it. Call after Finish.
  std::vector<TrajectoryEntry> Trajectory() const;
  std::vector<TrajectoryEntry> KeyframeTrajectory() const;
  OdometryStats stats() const;
  // The next frame goes to the initializer: nothing can be tracked until a segment starts.
  bool initializing() const { return tracker_.initializing(); }
  // Initializing, or (threaded, wait_for_first_reference) waiting for the back end's first
  // reference of the new segment: the next frame cannot be tracked before it arrives.
  bool starting_segment() const {
    return initializing() ||
           (threaded_ && options_.wait_for_first_reference && tracker_.provisional_reference());
  }
  // Threaded: what the system's load shedding lets the back end do (the densification, the
  // window's point budget; its own catch-up may leave out more), and what it left out so
  // far. Tracking thread; SetBackEndBudget is a no-op when not threaded.
  void SetBackEndBudget(const BackEndBudget& budget);
  BackEndStats back_end_stats() const;
  // Tracking-thread timings and mapping timings (merged).
  TimingStats timing() const;
  const OdometryOptions& options() const { return options_; }
  PhotometricMode mode() const { return mode_; }
  bool threaded() const { return threaded_; }

 private:
  struct Worker;
  void HandleBackEndOutput(BackEndOutput output, std::vector<OdometryEvent>* events);
  void DrainWorker(std::vector<OdometryEvent>* events, bool wait_for_reference);

  OdometryOptions options_;
  PhotometricMode mode_;
  bool threaded_;
  FrameTracker tracker_;
  std::unique_ptr<WindowBackEnd> back_end_;  // owned by the worker thread when threaded
  std::unique_ptr<Worker> worker_;
  bool finished_ = false;
  BackEndStats final_back_end_stats_;
  int stale_reference_waits_ = 0;  // tracking thread
  double stale_reference_wait_s_ = 0.0;
  int first_reference_waits_ = 0;
  double first_reference_wait_s_ = 0.0;
};

}  // namespace mgso::odometry
