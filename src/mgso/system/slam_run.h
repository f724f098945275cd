#pragma once
// The MGSO system end to end (the `mgso run` command): the odometry tracks every frame and
// its events feed the online Gaussian mapper, which trains the 3DGS map while frames arrive.
//
// Two runners share the components, the event routing and the finish (slam_runners.h):
//
// Threaded (the default; the real-time path). Threads and what each owns:
//   reader    the dataset and the FramePreparer (frame_reader.h): reads, undistorts and
//             builds pyramids, releases frames at their time in real-time mode and drops
//             (counts) a frame that finds the tracker's queue full.
//   tracking  (the caller's thread) the odometry's front end: coarse tracking against the
//             newest keyframe, the keyframe decision, initialization; the load-shedding
//             level (load_shedding.h); posts events to the mapper without ever waiting.
//   back end  the odometry's window (odometry::Odometry, threaded): candidate tracing,
//             keyframes, window optimization, activation, marginalization; catches up as
//             DSO does (only the newest frame becomes a keyframe) and hands each new
//             tracking reference over as soon as it exists.
//   densify   the MGSO densification after the back end's work (odometry::PointStage, at
//             odometry.point_thread_priority): completes the keyframe events in order and
//             sheds its own load when behind.
//   mapping   the mapping::Mapper at the lowest scheduling class (run.mapper_priority):
//             takes the events that arrived and trains one iteration at a time in between;
//             pauses while the system sheds load.
// After the stream the caller's thread runs the final iterations with every core.
//
// Inline (`deterministic`): reader, odometry (single-thread mode), mapper in the caller's
// thread in turn, with run.iterations_per_frame training iterations after each frame: the
// result repeats bit for bit.
//
// The threads share nothing mutable: frames (shared immutable PreparedFrame) and events
// travel as values through util::BoundedQueue; counters are atomics.

#include <atomic>
#include <string>
#include <vector>

#include "mgso/eval/frame_exposure.h"
#include "mgso/io/dataset.h"
#include "mgso/io/point_cloud_ply.h"
#include "mgso/mapping/mapper.h"
#include "mgso/odometry/odometry.h"
#include "mgso/splat/gaussians.h"
#include "mgso/system/config.h"
#include "mgso/system/live_updates.h"
#include "mgso/system/load_shedding.h"
#include "mgso/util/options.h"
#include "mgso/util/progress.h"
#include "mgso/util/timer.h"

namespace mgso::system {

// Settings of a whole run that belong to no component ("run.*").
struct RunSettings {
  // Training iterations on the output map after the last frame (0: none).
  int final_iterations = 1000;
  // Render threads of the final iterations in the threaded runner (0: every core; the
  // deterministic runner keeps mapping.trainer.render.num_threads).
  int final_threads = 0;
  // Frames the reader may hold ahead of the tracker.
  int frame_queue = 32;
  // Events the tracker may post ahead of the mapper. When full, per-frame pose events are
  // dropped (counted); events that carry keyframes wait in the tracker, in order.
  int event_queue = 4096;
  // Scheduling class of the mapping thread while frames arrive: idle (SCHED_IDLE: it runs
  // only on CPU time no other thread wants), nice19, nice10, or normal.
  std::string mapper_priority = "idle";
  // Threads of the mapper's training and seeding while frames arrive (threaded runner): the
  // mapping thread and mapper_threads − 1 helpers of its own at mapper_priority, which take
  // only CPU time that tracking leaves (ThreadPool's own workers). 0: keep
  // mapping.trainer.render.num_threads, on oneTBB's workers.
  int mapper_threads = 2;
  // Real time: the mapper also pauses while the densification's thread is behind (skipping
  // extra-point traces), so that the densification, which seeds the map, comes first (the
  // stated order: mapper, then densification). Both run at a low scheduling class and the
  // kernel does not always move the densification off a core another process keeps busy.
  bool mapper_yields_to_densification = true;
  // Real time: while a segment initializes, the initializer takes the newest frame and
  // passes over older ones (counted in initializer_skipped_frames); false: every frame in
  // order (a slow initializer then fills the frame queue).
  bool initializer_takes_newest = false;
  // Real-time playback of a recorded sequence, as DSO's: decode every frame before the
  // clock starts (skipped, with a warning, when the decoded frames exceed preload_max_mb),
  // and hold the clock while a segment starts: while it initializes and until the back
  // end's first reference (odometry.wait_for_first_reference); frames are then released
  // one at a time as the tracker takes them, and the clock restarts at the first frame
  // after. Live streams get neither. frame_reader.h.
  bool preload = true;
  int preload_max_mb = 4096;
  bool hold_clock_while_initializing = true;
  // Deterministic mode only: training iterations after each frame.
  int iterations_per_frame = 3;
  // Evaluation against the input frames: every eval_every-th frame (the paper: 5), and how
  // many of them are written as render | input images.
  int eval_every = 5;
  int renders = 3;
  LoadSheddingOptions shedding;

  template <class V>
  void VisitFields(V&& v) {
    v("final_iterations", final_iterations);
    v("final_threads", final_threads);
    v("frame_queue", frame_queue);
    v("event_queue", event_queue);
    v("mapper_priority", mapper_priority);
    v("mapper_threads", mapper_threads);
    v("mapper_yields_to_densification", mapper_yields_to_densification);
    v("initializer_takes_newest", initializer_takes_newest);
    v("preload", preload);
    v("preload_max_mb", preload_max_mb);
    v("hold_clock_while_initializing", hold_clock_while_initializing);
    v("iterations_per_frame", iterations_per_frame);
    v("eval_every", eval_every);
    v("renders", renders);
    v("shedding", shedding);
  }
  void Validate() const;  // InputError naming "run.<field>"
};

// Everything `mgso run` reads from --config and --set: the odometry run's tree plus the
// mapper's and the run's settings.
struct SlamConfig {
  SystemConfig system;
  mapping::MapperOptions mapping;
  RunSettings run;

  template <class V>
  void VisitFields(V&& v) {
    system.VisitFields(v);
    v("mapping", mapping);
    v("run", run);
  }
  void Validate() const;
};

struct SlamRunOptions {
  bool realtime = false;       // feed frames at the dataset's rate by the wall clock
  bool deterministic = false;  // one thread, fixed iterations per frame (see above)
  double fps = 0.0;            // real-time rate; 0: the dataset's
  // Set (e.g. by a SIGINT handler) to stop: the frames read so far are finished, no final
  // iterations run, and the result holds what was processed.
  const std::atomic<bool>* stop = nullptr;
  // A live observer (the viewer of `mgso run --view`): the run offers it frames, stats and
  // map snapshots and never waits for it (live_updates.h). Null: none.
  LiveChannel* live = nullptr;
};

// Per-frame tracking latency: from the frame's release (its due time in real time) to the
// end of its tracking, queueing included; in the inline runner, the frame's own work.
struct LatencySummary {
  int frames = 0;
  double p50_ms = 0.0;
  double p95_ms = 0.0;
  double max_ms = 0.0;
  double mean_ms = 0.0;
};
LatencySummary SummarizeLatencies(std::vector<double> latencies_ms);

// One frame's tracking latency (tracking_latency.txt).
struct FrameLatency {
  int frame_id = 0;
  double timestamp = 0.0;
  double ms = 0.0;
  // Released on demand while the clock was held for an initialization (frame_reader.h):
  // its latency is its own tracking time.
  bool on_demand = false;
};

// CPU time each thread used (CLOCK_THREAD_CPUTIME_ID), seconds; 0 for threads the runner
// did not have.
struct ThreadCpu {
  double reader_s = 0.0;  // while frames were released (a preload not included)
  double tracking_s = 0.0;
  double back_end_s = 0.0;
  double mapping_s = 0.0;  // during the stream
  double final_s = 0.0;    // the final iterations (wall time, every core)
};

// How often the mapper trained on a keyframe (mapping::MapperKeyframeInfo::uses): where the
// iterations of a run went.
struct KeyframeUses {
  int segment = -1;
  int keyframe_id = -1;
  int frame_id = -1;
  double timestamp = 0.0;
  int stream_uses = 0;  // by the end of the stream (before the final iterations)
  int uses = 0;         // in all
};

struct SlamRunResult {
  PinholeCamera camera;  // the undistorted pinhole the map was trained with
  std::vector<odometry::TrajectoryEntry> trajectory;  // every tracked frame, final poses
  std::vector<odometry::TrajectoryEntry> keyframes;
  std::vector<io::CloudPoint> points;  // every keyframe's final points, world
  splat::Gaussians map;                // the output segment's map
  std::vector<std::uint32_t> map_ids;  // its Gaussians' ids (mapping::Mapper::Ids)
  int map_segment = -1;
  // Every tracked frame of the map's segment with a known brightness: its exposure relative
  // to the map's colours (identity with mapping.exposure off).
  std::vector<eval::FrameExposure> map_exposures;
  odometry::OdometryStats odometry_stats;
  mapping::MapperStats mapper_stats;
  TimingStats odometry_timing;
  TimingStats mapper_timing;
  int frames_read = 0;        // decoded (tracked, lost, or dropped)
  int frames_tracked_in = 0;  // handed to the tracker
  int dropped_frames = 0;     // real-time: not tracked because the tracker was behind
  int unreadable_frames = 0;
  // Threaded: frames the initializer passed over for a newer one (never trackable: no
  // segment had started). Not among dropped_frames.
  int initializer_skipped_frames = 0;
  int dropped_events = 0;   // pose events dropped because the mapper's queue was full
  int deferred_events = 0;  // keyframe events that waited in the tracker for room
  int mapping_iterations = 0;
  int final_iterations = 0;      // of them, after the last frame
  double mapper_paused_s = 0.0;  // the mapper waited while the system shed load
  // The mapper waited for the densification (run.mapper_yields_to_densification).
  double mapper_yielded_s = 0.0;
  int preloaded_frames = 0;   // decoded before the clock started (run.preload)
  double preload_s = 0.0;     // wall time of the preload
  double clock_held_s = 0.0;  // the real-time clock stood while segments initialized
  double wall_s = 0.0;
  double tracking_s = 0.0;    // tracking thread busy time
  double stream_s = 0.0;      // from the first frame's release to the last frame tracked
  bool interrupted = false;   // stopped by SlamRunOptions::stop
  double tracking_fps = 0.0;  // frames tracked per second of tracking-thread time
  LatencySummary latency;     // every frame handed to the tracker
  std::vector<FrameLatency> frame_latencies;
  ThreadCpu cpu;
  LoadSheddingStats shedding;
  odometry::BackEndStats back_end;
  std::vector<KeyframeUses> keyframe_uses;  // every stored keyframe, by segment, then id
};

// Validates the config (InputError). Reports progress (frames, keyframes, Gaussians,
// mapping iterations/s, dropped frames, shedding level) when given.
SlamRunResult RunSlam(io::Dataset& dataset, const SlamConfig& config, const SlamRunOptions& options,
                      ProgressReporter* progress);

}  // namespace mgso::system
