#pragma once
// The MGSO system end to end (the `mgso run` command): the odometry tracks every frame and
// its events feed the online Gaussian mapper, which trains the 3DGS map while frames arrive.
//
// Threads and what each owns:
//   reader    the dataset and the FramePreparer: reads frames in order, undistorts and
//             builds their pyramids, and hands them to the tracker through a bounded queue.
//             In real-time mode it releases frame i at start + (t_i − t_0) by the wall
//             clock and drops it (counted) when the queue is full: the tracker could not
//             keep up, as DSO's real-time mode skips frames.
//   tracking  (the caller's thread) the odometry: tracking, window optimization and the
//             MGSO point cloud, in one thread (the odometry's deterministic mode, so its
//             results do not depend on the machine's load); it posts every event to the
//             mapper's queue with TryPush and never waits for the mapper.
//   mapping   the mapping::Mapper: takes the events that arrived (keyframes, pose updates,
//             final poses and points) and trains one iteration at a time in between.
// The threads share nothing mutable: frames (shared immutable PreparedFrame) and events
// travel as values through util::BoundedQueue. `deterministic` runs all three in the
// caller's thread, with a fixed number of training iterations after each frame: the result
// repeats bit for bit.

#include <atomic>
#include <string>
#include <vector>

#include "mgso/io/dataset.h"
#include "mgso/io/point_cloud_ply.h"
#include "mgso/mapping/mapper.h"
#include "mgso/odometry/odometry.h"
#include "mgso/splat/gaussians.h"
#include "mgso/system/config.h"
#include "mgso/util/options.h"
#include "mgso/util/progress.h"
#include "mgso/util/timer.h"

namespace mgso::system {

// Settings of a whole run that belong to no component ("run.*").
struct RunSettings {
  // Training iterations on the output map after the last frame (0: none).
  int final_iterations = 1000;
  // Frames the reader may hold ahead of the tracker.
  int frame_queue = 32;
  // Events the tracker may post ahead of the mapper (beyond it they are dropped, counted).
  int event_queue = 4096;
  // Deterministic mode only: training iterations after each frame.
  int iterations_per_frame = 3;
  // Evaluation against the input frames: every eval_every-th frame (the paper: 5), and how
  // many of them are written as render | input images.
  int eval_every = 5;
  int renders = 3;

  template <class V>
  void VisitFields(V&& v) {
    v("final_iterations", final_iterations);
    v("frame_queue", frame_queue);
    v("event_queue", event_queue);
    v("iterations_per_frame", iterations_per_frame);
    v("eval_every", eval_every);
    v("renders", renders);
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
};

struct SlamRunResult {
  std::vector<odometry::TrajectoryEntry> trajectory;  // every tracked frame, final poses
  std::vector<odometry::TrajectoryEntry> keyframes;
  std::vector<io::CloudPoint> points;  // every keyframe's final points, world
  splat::Gaussians map;                // the output segment's map
  int map_segment = -1;
  odometry::OdometryStats odometry_stats;
  mapping::MapperStats mapper_stats;
  TimingStats odometry_timing;
  TimingStats mapper_timing;
  int frames_read = 0;        // decoded (tracked, lost, or dropped)
  int frames_tracked_in = 0;  // handed to the tracker
  int dropped_frames = 0;     // real-time: not tracked because the tracker was behind
  int unreadable_frames = 0;
  int dropped_events = 0;  // the mapper's queue was full
  int mapping_iterations = 0;
  int final_iterations = 0;  // of them, after the last frame
  double wall_s = 0.0;
  double tracking_s = 0.0;    // tracking thread busy time
  double stream_s = 0.0;      // from the first frame's release to the last frame tracked
  bool interrupted = false;   // stopped by SlamRunOptions::stop
  double tracking_fps = 0.0;  // frames tracked per second of tracking-thread time
};

// Validates the config (InputError). Reports progress (frames, fps, keyframes, Gaussians,
// mapping iterations/s) when given.
SlamRunResult RunSlam(io::Dataset& dataset, const SlamConfig& config, const SlamRunOptions& options,
                      ProgressReporter* progress);

}  // namespace mgso::system
