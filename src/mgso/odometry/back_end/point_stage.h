#pragma once
// Where the WindowBackEnd's KeyframePointExtension (MGSO's densification) runs: after the
// window's work, and in the threaded odometry on its own thread, so that it never delays
// the next keyframe (issue: "the densification runs after the back end's work").
//
// The WindowBackEnd submits value commands (snapshots of the window, KeyframeView) in the
// order it would have called the extension. The events that carry keyframe points
// (KeyframeEvent, WindowUpdateEvent, KeyframeFinalEvent) are submitted with the odometry's
// own points; the stage appends the extension's points and hands them on in order.
//
// - Inline (the default; deterministic mode): each command runs at once and its event comes
//   back in Submit's `events`, exactly as a direct call would.
// - Threaded (StartThread): commands queue for the stage's thread, which posts completed
//   events to the sink in submission order. In real time the stage sheds its own load when
//   it is behind, counted in back-end steps (BeginStep: one per frame the back end
//   processes) submitted after the command's own: it skips extra-point traces (OnFrame)
//   more than kTraceBacklog steps behind and throttles the interpolation more than
//   kThrottleBacklog behind (more than kQueuedTraceBacklog behind a trace is not even queued,
//   so a stage that falls far behind holds a bounded number of frames); events are never
//   dropped: a full
//   queue (kQueueCapacity, ~100 keyframes' commands) makes Submit wait. Offline it does all
//   the work.
//
// Owned by the WindowBackEnd; Submit is called on the WindowBackEnd's thread.

#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "mgso/odometry/back_end/keyframe_point_extension.h"
#include "mgso/util/bounded_queue.h"
#include "mgso/util/timer.h"

namespace mgso::odometry {

// A tracked frame for OnFrame.
struct PointFrameCommand {
  std::vector<KeyframeView> window;
  std::shared_ptr<const PreparedFrame> frame;
  SE3d cam_from_world;
  AffineBrightness brightness;
};
// The newest keyframe has been optimized (OnKeyframe).
struct PointKeyframeCommand {
  std::vector<KeyframeView> window;
  std::vector<Vec2f> taken;
};
// A keyframe or window-update event: `keyframes` are the views of the keyframes it carries,
// in its order (one for a KeyframeEvent).
struct PointEventCommand {
  OdometryEvent event;
  std::vector<KeyframeView> keyframes;
  bool throttled = false;  // the system sheds load
};
// window[slot] leaves the window: FinalizeKeyframe, its final points, Forget.
struct PointFinalCommand {
  std::vector<KeyframeView> window;
  int slot = 0;
  KeyframeFinalEvent event;
};
using PointCommand =
    std::variant<PointFrameCommand, PointKeyframeCommand, PointEventCommand, PointFinalCommand>;

struct PointStageStats {
  int skipped_traces = 0;    // OnFrame commands left out (real time, stage behind)
  int throttled_events = 0;  // events completed with the extension throttled
  double cpu_s = 0.0;        // CPU time of the stage's thread (after StopThread)
  // Now: commands are queued and the stage trails the back end by more than kTraceBacklog
  // steps, so that it skips traces (threaded only).
  bool behind = false;
};

class PointStage {
 public:
  using Sink = std::function<void(std::vector<OdometryEvent>)>;
  static constexpr std::int64_t kTraceBacklog = 2;
  static constexpr std::int64_t kThrottleBacklog = 1;
  // Traces are not even queued this many steps behind the last command run.
  static constexpr std::int64_t kQueuedTraceBacklog = 8;

  explicit PointStage(std::unique_ptr<KeyframePointExtension> extension);
  ~PointStage();
  PointStage(const PointStage&) = delete;
  PointStage& operator=(const PointStage&) = delete;

  bool has_extension() const { return extension_ != nullptr; }

  // The back end starts on a new frame (or ends a segment): the commands submitted from
  // now on belong to it.
  void BeginStep() { steps_.fetch_add(1, std::memory_order_relaxed); }

  // Inline: runs the command and appends its completed event to `events`. Threaded: queues
  // it (its event goes to the sink). Rethrows an error of the stage's thread.
  void Submit(PointCommand command, std::vector<OdometryEvent>* events);

  // From now on commands run on the stage's own thread (only with an extension).
  // `realtime`: shed load when behind (see above). `priority`: the thread's scheduling
  // class (util/thread_priority.h).
  void StartThread(Sink sink, bool realtime, const std::string& priority);
  // Stops the thread after its current command and runs what is still queued on the
  // caller's thread (the sink gets it); inline again afterwards. Never throws: an error is
  // kept for error().
  void StopThread();
  std::exception_ptr error() const;

  // The stage's thread's counts and timings (read after StopThread when threaded).
  PointStageStats stats() const;
  const TimingStats& timing() const { return timing_; }

 private:
  struct Queued {
    PointCommand command;
    std::int64_t step = 0;
  };
  // Runs one command; `behind`: back-end steps submitted after its own (0 inline).
  void Run(PointCommand& command, std::int64_t behind, std::vector<OdometryEvent>* events);
  void Complete(PointEventCommand& command, std::vector<OdometryEvent>* events);
  void Loop();

  std::unique_ptr<KeyframePointExtension> extension_;
  TimingStats timing_;  // the thread running the commands
  bool realtime_ = false;
  Sink sink_;
  std::unique_ptr<BoundedQueue<Queued>> queue_;  // threaded only
  std::atomic<std::int64_t> steps_{0};           // BeginStep calls
  std::atomic<std::int64_t> done_step_{0};       // step of the last command the thread ran
  std::atomic<std::int64_t> queued_{0};          // commands pushed and not yet run
  std::atomic<bool> stopping_{false};            // StopThread: the caller runs the rest
  std::thread thread_;
  std::exception_ptr error_;  // set by the thread before it closes the queue
  std::atomic<int> skipped_traces_{0};
  std::atomic<int> throttled_events_{0};
  double cpu_s_ = 0.0;  // written by the thread before it ends
};

}  // namespace mgso::odometry
