#include "mgso/system/slam_run.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "mgso/densify/keyframe_densifier.h"
#include "mgso/system/odometry_run.h"
#include "mgso/system/slam_runners.h"
#include "mgso/util/error.h"
#include "mgso/util/thread_pool.h"
#include "mgso/util/thread_priority.h"

namespace mgso::system {
namespace detail {
namespace {

odometry::PhotometricMode ModeOf(const SlamConfig& config, const FrameReader& reader) {
  return odometry::ResolvePhotometricMode(config.system.odometry.photometric_mode,
                                          reader.preparer().photometrically_calibrated());
}

ReaderSettings ReaderSettingsFor(const RunSettings& run, const SlamRunOptions& options,
                                 const std::atomic<bool>& initializing) {
  ReaderSettings settings;
  settings.realtime = options.realtime;
  settings.fps = options.fps;
  settings.stop = options.stop;
  // Playback of a recorded sequence only: the inline runner never runs in real time.
  settings.preload = run.preload;
  settings.max_preload_bytes = static_cast<std::size_t>(run.preload_max_mb) << 20;
  settings.hold_clock = run.hold_clock_while_initializing ? &initializing : nullptr;
  return settings;
}

}  // namespace

SlamParts::SlamParts(io::Dataset& dataset, const SlamConfig& slam_config,
                     const SlamRunOptions& run_options, bool threaded)
    : config(slam_config),
      options(run_options),
      reader(dataset, slam_config.system,
             ReaderSettingsFor(slam_config.run, run_options, initializing), counts),
      odometry(slam_config.system.odometry, ModeOf(slam_config, reader), threaded,
               std::make_unique<densify::KeyframeDensifier>(slam_config.system.points,
                                                            slam_config.system.odometry),
               /*realtime=*/threaded),
      mapper(slam_config.mapping, reader.preparer().camera()) {}

bool SlamParts::Stopped() const {
  return options.stop != nullptr && options.stop->load(std::memory_order_relaxed);
}

void SlamParts::OfferLiveFrame(const std::vector<odometry::OdometryEvent>& events,
                               const FramePtr& frame) {
  if (options.live == nullptr || frame == nullptr) return;
  for (const odometry::OdometryEvent& event : events) {
    const auto* pose = std::get_if<odometry::FramePoseEvent>(&event);
    if (pose == nullptr || !pose->tracked || pose->frame_id != frame->id) continue;
    LiveFrame live;
    live.frame_id = pose->frame_id;
    live.timestamp = pose->timestamp;
    live.segment = pose->segment;
    live.is_keyframe = pose->is_keyframe;
    live.world_from_cam = pose->world_from_cam;
    live.rgb = std::shared_ptr<const ImageRgb8>(frame, &frame->rgb);  // shares the frame
    options.live->Offer(std::move(live), live_clock.ElapsedSeconds());
    return;
  }
}

void SlamParts::OfferLiveStats(int shed_level, int mapping_iterations, int gaussians) {
  if (options.live == nullptr) return;
  const double now = live_clock.ElapsedSeconds();
  if (!options.live->StatsDue(now)) return;
  LiveStats stats;
  stats.frames_read = counts.read.load(std::memory_order_relaxed);
  stats.tracked = result.frames_tracked_in;
  stats.dropped = counts.dropped.load(std::memory_order_relaxed);
  stats.keyframes = odometry.stats().keyframes;
  stats.gaussians = gaussians;
  stats.iterations = mapping_iterations;
  stats.shed_level = shed_level;
  stats.elapsed_s = now;
  options.live->Offer(stats, now);
}

void SlamParts::OfferLiveMap(const mapping::Mapper& trained) {
  if (options.live == nullptr) return;
  const double now = live_clock.ElapsedSeconds();
  if (!options.live->MapDue(now)) return;
  LiveMap live;
  live.segment = trained.output_segment();
  if (live.segment < 0) return;
  live.iterations = trained.iterations();
  live.map = trained.Map(live.segment);
  live.ids = trained.Ids(live.segment);
  options.live->Offer(std::move(live), now);
}

void SlamParts::CollectPoints(const std::vector<odometry::OdometryEvent>& events) {
  for (const odometry::OdometryEvent& event : events) {
    if (const auto* final_event = std::get_if<odometry::KeyframeFinalEvent>(&event)) {
      AppendWorldPoints(*final_event, reader.preparer().camera(), &result.points);
    }
  }
}

void MapperProgress::Publish(const mapping::Mapper& mapper) {
  iterations.store(mapper.iterations(), std::memory_order_relaxed);
  gaussians.store(mapper.num_gaussians(), std::memory_order_relaxed);
}

std::string ProgressText(const SlamParts& parts, const MapperProgress& mapper, double mapping_rate,
                         int shed_level) {
  const odometry::OdometryStats s = parts.odometry.stats();
  std::string text = "kf " + std::to_string(s.keyframes) + " | " +
                     std::to_string(mapper.gaussians.load()) + " gauss | map " +
                     std::to_string(static_cast<int>(std::lround(mapping_rate))) +
                     " it/s | dropped " + std::to_string(parts.counts.dropped.load());
  if (shed_level > 0) text += " | shed " + std::to_string(shed_level);
  return text;
}

namespace {

// Every stored keyframe's uses so far, as stream and total uses.
std::vector<KeyframeUses> CollectKeyframeUses(const mapping::Mapper& mapper) {
  std::vector<KeyframeUses> uses;
  for (int segment : mapper.segments()) {
    for (int id : mapper.KeyframeIds(segment)) {
      const std::optional<mapping::MapperKeyframeInfo> info = mapper.KeyframeInfo(segment, id);
      if (!info) continue;
      uses.push_back({segment, id, info->frame_id, info->timestamp, info->uses, info->uses});
    }
  }
  return uses;
}

}  // namespace

void RunFinalIterations(SlamParts& parts, int render_threads) {
  if (render_threads >= 0) parts.mapper.SetRenderThreads(render_threads);
  Stopwatch watch;
  mapping::Mapper& mapper = parts.mapper;
  parts.result.keyframe_uses = CollectKeyframeUses(mapper);
  int& n = parts.result.final_iterations;
  for (n = 0; n < parts.config.run.final_iterations && !parts.Stopped(); ++n) {
    if (!mapper.TrainStep(mapper.output_segment())) break;
    parts.OfferLiveMap(mapper);
    parts.OfferLiveStats(0, mapper.iterations(), mapper.num_gaussians());
  }
  for (KeyframeUses& k : parts.result.keyframe_uses) {
    if (const auto info = mapper.KeyframeInfo(k.segment, k.keyframe_id)) k.uses = info->uses;
  }
  parts.result.cpu.final_s = watch.ElapsedSeconds();
}

}  // namespace detail

LatencySummary SummarizeLatencies(std::vector<double> latencies_ms) {
  LatencySummary s;
  s.frames = static_cast<int>(latencies_ms.size());
  if (latencies_ms.empty()) return s;
  std::sort(latencies_ms.begin(), latencies_ms.end());
  // Nearest rank: the smallest value with at least p of the frames at or below it.
  auto percentile = [&](double p) {
    const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(s.frames)));
    return latencies_ms[std::clamp<std::size_t>(rank, 1, latencies_ms.size()) - 1];
  };
  s.p50_ms = percentile(0.50);
  s.p95_ms = percentile(0.95);
  s.max_ms = latencies_ms.back();
  double sum = 0.0;
  for (double v : latencies_ms) sum += v;
  s.mean_ms = sum / s.frames;
  return s;
}

void RunSettings::Validate() const {
  Require(final_iterations >= 0, "run.final_iterations", "must be non-negative");
  const std::string thread_range = "must be in [0, " + std::to_string(kMaxThreads) + "]";
  Require(final_threads >= 0 && final_threads <= kMaxThreads, "run.final_threads", thread_range);
  Require(mapper_threads >= 0 && mapper_threads <= kMaxThreads, "run.mapper_threads", thread_range);
  Require(frame_queue >= 1, "run.frame_queue", "must be at least 1");
  Require(event_queue >= 16, "run.event_queue", "must be at least 16");
  Require(IsThreadPriority(mapper_priority), "run.mapper_priority",
          "must be idle, nice19, nice10 or normal");
  Require(preload_max_mb >= 0, "run.preload_max_mb", "must be non-negative");
  Require(iterations_per_frame >= 0, "run.iterations_per_frame", "must be non-negative");
  Require(eval_every >= 1, "run.eval_every", "must be at least 1");
  Require(renders >= 0, "run.renders", "must be non-negative");
  shedding.Validate();
}

void SlamConfig::Validate() const {
  system.Validate();
  mapping.Validate();
  run.Validate();
}

SlamRunResult RunSlam(io::Dataset& dataset, const SlamConfig& config, const SlamRunOptions& options,
                      ProgressReporter* progress) {
  config.Validate();
  Stopwatch wall;
  // The odometry's back end gets its own thread in real time only: offline (every frame,
  // as fast as it can) the window keeps up with every frame in the tracking thread, so the
  // trajectory does not depend on the machine's speed (DSO's linearizeOperation).
  const bool threaded_back_end = options.realtime && !options.deterministic;
  detail::SlamParts parts(dataset, config, options, threaded_back_end);
  const PinholeCamera& camera = parts.reader.preparer().camera();
  spdlog::info(
      "run: {} {}x{}, photometric mode {}, points {}, {}", dataset.info().format, camera.width,
      camera.height, odometry::PhotometricModeName(parts.odometry.mode()),
      config.system.points.mode,
      options.deterministic ? "deterministic" : (options.realtime ? "real time" : "every frame"));
  if (options.deterministic) {
    detail::RunInline(parts, progress);
  } else {
    detail::RunThreaded(parts, progress);
  }
  if (progress != nullptr) progress->Finish();

  SlamRunResult& result = parts.result;
  result.interrupted = parts.Stopped();
  result.trajectory = parts.odometry.Trajectory();
  result.keyframes = parts.odometry.KeyframeTrajectory();
  result.odometry_stats = parts.odometry.stats();
  result.odometry_timing = parts.odometry.timing();
  result.back_end = parts.odometry.back_end_stats();
  result.cpu.back_end_s = result.back_end.cpu_s;
  result.map_segment = parts.mapper.output_segment();
  result.map = parts.mapper.FinalMap();
  result.map_ids = parts.mapper.Ids(result.map_segment);
  result.camera = parts.reader.preparer().camera();
  for (const odometry::TrajectoryEntry& e : result.trajectory) {
    if (e.segment != result.map_segment || !e.brightness.known) continue;
    result.map_exposures.push_back(
        {e.timestamp, parts.mapper.ExposureOf(result.map_segment, e.brightness)});
  }
  result.mapper_stats = parts.mapper.stats();
  result.mapper_timing = parts.mapper.timing();
  result.mapper_timing.Merge(parts.mapper.TrainerTiming());
  result.mapping_iterations = parts.mapper.iterations();
  result.frames_read = parts.counts.read.load();
  result.dropped_frames = parts.counts.dropped.load();
  result.unreadable_frames = parts.counts.unreadable.load();
  result.preloaded_frames = parts.reader.preloaded();
  result.preload_s = parts.reader.preload_s();
  result.clock_held_s = parts.reader.held_s();
  result.tracking_fps =
      result.tracking_s > 0.0 ? result.frames_tracked_in / result.tracking_s : 0.0;
  std::vector<double> latencies_ms;
  for (const FrameLatency& f : parts.latencies) latencies_ms.push_back(f.ms);
  result.latency = SummarizeLatencies(std::move(latencies_ms));
  result.frame_latencies = std::move(parts.latencies);
  result.wall_s = wall.ElapsedSeconds();
  return std::move(result);
}

}  // namespace mgso::system
