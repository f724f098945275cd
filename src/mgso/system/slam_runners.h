#pragma once
// Inside RunSlam (slam_run.h): the components of one run, what both runners share (event
// routing into points.ply, the final iterations, the result), and the two runners.

#include <memory>
#include <vector>

#include "mgso/system/frame_reader.h"
#include "mgso/system/slam_run.h"

namespace mgso::system::detail {

// The components of one run, built for either runner.
struct SlamParts {
  // threaded: the odometry's back end in its own thread (the threaded runner).
  SlamParts(io::Dataset& dataset, const SlamConfig& config, const SlamRunOptions& options,
            bool threaded);

  bool Stopped() const;
  // Keeps the final points of the keyframes among `events` (points.ply).
  void CollectPoints(const std::vector<odometry::OdometryEvent>& events);

  // The live observer's messages (options.live; nothing without one). Tracking thread:
  // the pose of `frame` when `events` hold its tracked FramePoseEvent, and the stats when
  // due. Mapping thread: a copy of the map when due.
  void OfferLiveFrame(const std::vector<odometry::OdometryEvent>& events, const FramePtr& frame);
  void OfferLiveStats(int shed_level, int mapping_iterations, int gaussians);
  void OfferLiveMap(const mapping::Mapper& trained);

  const SlamConfig& config;
  const SlamRunOptions& options;
  ReaderCounts counts;
  // True while the odometry initializes a segment (set by the tracking thread after each
  // frame; the reader holds the real-time clock meanwhile, run.hold_clock_while_initializing).
  std::atomic<bool> initializing{true};
  FrameReader reader;
  odometry::Odometry odometry;
  mapping::Mapper mapper;
  SlamRunResult result;
  std::vector<FrameLatency> latencies;  // per frame handed to the tracker
  Stopwatch live_clock;                 // the live messages' periods
};

// What the mapping thread publishes for the tracker's progress line (the mapper itself
// belongs to the mapping thread alone).
struct MapperProgress {
  std::atomic<int> iterations{0};
  std::atomic<int> gaussians{0};
  void Publish(const mapping::Mapper& mapper);
};

std::string ProgressText(const SlamParts& parts, const MapperProgress& mapper, double mapping_rate,
                         int shed_level);

// Reader, odometry and mapper in turn in the caller's thread (deterministic).
void RunInline(SlamParts& parts, ProgressReporter* progress);
// Reader, tracking (the caller), back end and mapping threads (the real-time path).
void RunThreaded(SlamParts& parts, ProgressReporter* progress);

// After the stream: run.final_iterations on the output map (none once stopped), with
// `render_threads` (0: every core) unless negative (keep the configured count).
void RunFinalIterations(SlamParts& parts, int render_threads);

}  // namespace mgso::system::detail
