#include "mgso/system/slam_run.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <unistd.h>

#include "mgso/densify/keyframe_densifier.h"
#include "mgso/odometry/frame_preparer.h"
#include "mgso/system/odometry_run.h"
#include "mgso/util/bounded_queue.h"
#include "mgso/util/error.h"

namespace mgso::system {
namespace {

using FramePtr = std::shared_ptr<const odometry::PreparedFrame>;

// The mapping thread yields to tracking when they share a core (Linux: a thread's nice
// value is its own). Best effort: without the permission nothing changes.
void LowerThisThreadsPriority() {
  const int nice_value = 10;
  if (setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), nice_value) != 0) {
    spdlog::debug("could not lower the mapping thread's priority");
  }
}

bool Stopped(const SlamRunOptions& options) {
  return options.stop != nullptr && options.stop->load(std::memory_order_relaxed);
}

// Counts the reader publishes for the tracker's progress line and the result.
struct ReaderCounts {
  std::atomic<int> read{0};
  std::atomic<int> dropped{0};
  std::atomic<int> unreadable{0};
};

// What the mapping thread publishes for the tracker's progress line (the mapper itself
// belongs to the mapping thread alone).
struct MapperProgress {
  std::atomic<int> iterations{0};
  std::atomic<int> gaussians{0};

  void Publish(const mapping::Mapper& mapper) {
    iterations.store(mapper.iterations(), std::memory_order_relaxed);
    gaussians.store(mapper.num_gaussians(), std::memory_order_relaxed);
  }
};

// Reads frames [first, end) by step and prepares them (undistortion, pyramid); `deliver`
// takes each one, at its time in real-time mode, and returns false to stop. Unreadable
// frames are reported and skipped.
class FrameReader {
 public:
  using Deliver = std::function<bool(FramePtr)>;

  FrameReader(io::Dataset& dataset, const SlamConfig& config, const SlamRunOptions& options,
              ReaderCounts& counts)
      : dataset_(dataset),
        config_(config),
        options_(options),
        preparer_(dataset.info()),
        counts_(counts) {}

  void Run(const Deliver& deliver) {
    const SystemConfig& sys = config_.system;
    const int size = dataset_.size().value_or(-1);
    const int end = sys.last_frame < 0 ? size : std::min(size, sys.last_frame);
    const double fps = options_.fps > 0.0 ? options_.fps : dataset_.info().fps;
    std::optional<double> first_timestamp;
    int released = 0;
    const auto start = std::chrono::steady_clock::now();
    for (int i = sys.first_frame; end < 0 || i < end; i += sys.frame_step) {
      if (Stopped(options_)) break;
      io::Frame frame;
      try {
        frame = dataset_.ReadFrame(i);
      } catch (const InputError& e) {
        if (end < 0) break;  // the end of a stream
        spdlog::warn("skipping frame {}: {}", i, e.what());
        ++counts_.unreadable;
        continue;
      }
      ++counts_.read;
      FramePtr prepared = std::make_shared<odometry::PreparedFrame>(preparer_.Prepare(frame));
      if (options_.realtime) {
        // Due at the frame's offset in the sequence: its timestamps, or the count of frames
        // at a forced --fps.
        if (!first_timestamp) first_timestamp = frame.timestamp;
        const double offset_s =
            options_.fps > 0.0 ? released / fps : frame.timestamp - *first_timestamp;
        ++released;
        std::this_thread::sleep_until(start + std::chrono::duration<double>(offset_s));
      }
      if (!deliver(std::move(prepared))) break;
    }
  }

  const odometry::FramePreparer& preparer() const { return preparer_; }

 private:
  io::Dataset& dataset_;
  const SlamConfig& config_;
  const SlamRunOptions& options_;
  const odometry::FramePreparer preparer_;
  ReaderCounts& counts_;
};

// GCC 12 reports a null dereference inside std::optional<std::variant<…>>'s destructor
// as TryPop's result is destroyed (a known false positive of -Wnull-dereference).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
// The mapping thread's body: events as they come, one training iteration in between, then
// the final iterations.
void RunMapper(mapping::Mapper& mapper, BoundedQueue<odometry::OdometryEvent>& events,
               const SlamConfig& config, const SlamRunOptions& options, MapperProgress& progress,
               int* final_iterations) {
  using namespace std::chrono_literals;
  for (;;) {
    while (std::optional<odometry::OdometryEvent> event = events.TryPop()) mapper.Handle(*event);
    if (events.closed() && events.size() == 0) break;  // the tracker has finished
    if (mapper.TrainStep()) {
      progress.Publish(mapper);
      continue;
    }
    // Nothing to train on yet: wait for the next event.
    if (std::optional<odometry::OdometryEvent> event = events.PopFor(20ms)) mapper.Handle(*event);
  }
  for (*final_iterations = 0; *final_iterations < config.run.final_iterations && !Stopped(options);
       ++*final_iterations) {
    if (!mapper.TrainStep(mapper.output_segment())) break;
  }
}

#pragma GCC diagnostic pop

std::string ProgressText(const odometry::Odometry& odometry, const MapperProgress& mapper,
                         int dropped, double mapping_rate) {
  const odometry::OdometryStats s = odometry.stats();
  return "kf " + std::to_string(s.keyframes) + " | " + std::to_string(mapper.gaussians.load()) +
         " gauss | map " + std::to_string(static_cast<int>(std::lround(mapping_rate))) +
         " it/s | dropped " + std::to_string(dropped);
}

}  // namespace

void RunSettings::Validate() const {
  Require(final_iterations >= 0, "run.final_iterations", "must be non-negative");
  Require(frame_queue >= 1, "run.frame_queue", "must be at least 1");
  Require(event_queue >= 16, "run.event_queue", "must be at least 16");
  Require(iterations_per_frame >= 0, "run.iterations_per_frame", "must be non-negative");
  Require(eval_every >= 1, "run.eval_every", "must be at least 1");
  Require(renders >= 0, "run.renders", "must be non-negative");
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
  ReaderCounts counts;
  FrameReader reader(dataset, config, options, counts);
  const PinholeCamera& camera = reader.preparer().camera();
  const odometry::PhotometricMode mode = odometry::ResolvePhotometricMode(
      config.system.odometry.photometric_mode, reader.preparer().photometrically_calibrated());
  spdlog::info(
      "run: {} {}x{}, photometric mode {}, points {}, {}", dataset.info().format, camera.width,
      camera.height, odometry::PhotometricModeName(mode), config.system.points.mode,
      options.deterministic ? "deterministic" : (options.realtime ? "real time" : "every frame"));
  odometry::Odometry odometry(
      config.system.odometry, mode, /*threaded=*/false,
      std::make_unique<densify::KeyframeDensifier>(config.system.points, config.system.odometry));
  mapping::Mapper mapper(config.mapping, camera);
  BoundedQueue<odometry::OdometryEvent> events(static_cast<std::size_t>(config.run.event_queue));

  SlamRunResult result;
  MapperProgress mapper_progress;
  std::vector<odometry::OdometryEvent> out;
  auto dispatch = [&] {
    for (odometry::OdometryEvent& event : out) {
      if (const auto* final_event = std::get_if<odometry::KeyframeFinalEvent>(&event)) {
        AppendWorldPoints(*final_event, camera, &result.points);
      }
      if (options.deterministic) {
        mapper.Handle(event);
      } else if (!events.TryPush(std::move(event))) {
        ++result.dropped_events;
      }
    }
    out.clear();
  };
  Stopwatch stream;
  auto track = [&](FramePtr frame) {
    if (Stopped(options)) return false;
    Stopwatch busy;
    odometry.AddFrame(std::move(frame), &out);
    dispatch();
    result.tracking_s += busy.ElapsedSeconds();
    ++result.frames_tracked_in;
    if (options.deterministic) {
      for (int k = 0; k < config.run.iterations_per_frame; ++k) mapper.TrainStep();
      mapper_progress.Publish(mapper);
    }
    if (progress != nullptr) {
      const double rate =
          mapper_progress.iterations.load() / std::max(1e-3, stream.ElapsedSeconds());
      progress->Update(result.frames_tracked_in,
                       ProgressText(odometry, mapper_progress, counts.dropped.load(), rate));
    }
    return true;
  };

  std::exception_ptr reader_error, mapper_error;
  if (options.deterministic) {
    reader.Run(track);  // read, track and train in turn, in this thread
  } else {
    // Reader → tracker: a bounded queue; in real time a frame that finds it full is dropped.
    BoundedQueue<FramePtr> frames(static_cast<std::size_t>(config.run.frame_queue));
    std::jthread reader_thread([&] {
      try {
        reader.Run([&](FramePtr frame) {
          if (!options.realtime) return frames.Push(std::move(frame));
          if (!frames.TryPush(std::move(frame))) ++counts.dropped;
          return !frames.closed();
        });
      } catch (...) {
        reader_error = std::current_exception();
      }
      frames.Close();
    });
    std::jthread mapper_thread([&] {
      LowerThisThreadsPriority();
      try {
        RunMapper(mapper, events, config, options, mapper_progress, &result.final_iterations);
      } catch (...) {
        mapper_error = std::current_exception();
      }
      events.Close();  // the tracker's posts fail fast from now on
    });
    // If tracking throws, the queues are closed before the threads are joined (members are
    // destroyed in reverse order), so neither thread stays blocked.
    struct CloseOnExit {
      BoundedQueue<FramePtr>& frames;
      BoundedQueue<odometry::OdometryEvent>& events;
      ~CloseOnExit() {
        frames.Close();
        events.Close();
      }
    } close_on_exit{frames, events};
    while (std::optional<FramePtr> frame = frames.Pop()) {
      if (!track(std::move(*frame))) break;
    }
    frames.Close();  // wakes a reader blocked on a full queue after a stop
    reader_thread.join();
    odometry.Finish(&out);
    dispatch();
    result.stream_s = stream.ElapsedSeconds();
    events.Close();
    mapper_thread.join();
    if (reader_error) std::rethrow_exception(reader_error);
    if (mapper_error) std::rethrow_exception(mapper_error);
  }
  if (options.deterministic) {
    odometry.Finish(&out);
    dispatch();
    result.stream_s = stream.ElapsedSeconds();
    for (result.final_iterations = 0;
         result.final_iterations < config.run.final_iterations && !Stopped(options);
         ++result.final_iterations) {
      if (!mapper.TrainStep(mapper.output_segment())) break;
    }
  }
  if (progress != nullptr) progress->Finish();
  result.interrupted = Stopped(options);

  result.trajectory = odometry.Trajectory();
  result.keyframes = odometry.KeyframeTrajectory();
  result.odometry_stats = odometry.stats();
  result.odometry_timing = odometry.timing();
  result.map_segment = mapper.output_segment();
  result.map = mapper.FinalMap();
  result.mapper_stats = mapper.stats();
  result.mapper_timing = mapper.timing();
  result.mapper_timing.Merge(mapper.TrainerTiming());
  result.mapping_iterations = mapper.iterations();
  result.frames_read = counts.read.load();
  result.dropped_frames = counts.dropped.load();
  result.unreadable_frames = counts.unreadable.load();
  result.tracking_fps =
      result.tracking_s > 0.0 ? result.frames_tracked_in / result.tracking_s : 0.0;
  result.wall_s = wall.ElapsedSeconds();
  return result;
}

}  // namespace mgso::system
