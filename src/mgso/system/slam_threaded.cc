// The threaded runner of `mgso run`, the real-time path (threads and ownership:
// slam_run.h). The tracking thread never waits: not for the back end (it tracks against the
// newest reference it has), not for the mapper (events go through EventPipe), and it sheds
// load in a stated order (load_shedding.h) before the reader has to drop a frame.

#include <algorithm>
#include <chrono>
#include <deque>
#include <exception>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "mgso/system/slam_runners.h"
#include "mgso/util/bounded_queue.h"
#include "mgso/util/thread_priority.h"

namespace mgso::system::detail {
namespace {

using namespace std::chrono_literals;
using EventQueue = BoundedQueue<odometry::OdometryEvent>;

bool CarriesKeyframes(const odometry::OdometryEvent& event) {
  return !std::holds_alternative<odometry::FramePoseEvent>(event);
}

// The tracker's side of the event queue. Never blocks: a full queue (or one whose lock the
// low-priority mapper holds) drops per-frame pose events, counted, and keeps the events
// that carry keyframes here, in order, until there is room; they are never dropped.
class EventPipe {
 public:
  explicit EventPipe(EventQueue& queue) : queue_(queue) {}

  void Post(odometry::OdometryEvent event) {
    Flush();
    if (held_.empty() && queue_.TryMoveIn(event)) return;
    if (!CarriesKeyframes(event)) {
      ++dropped_pose_events_;
      return;
    }
    held_.push_back(std::move(event));
    ++deferred_;
  }

  // Moves held events into the queue while it has room.
  void Flush() {
    while (!held_.empty() && queue_.TryMoveIn(held_.front())) held_.pop_front();
  }

  // After the stream: delivers every held event, waiting for room (the mapper is running).
  void FlushBlocking() {
    while (!held_.empty()) {
      if (!queue_.Push(std::move(held_.front()))) break;  // closed: the mapper has failed
      held_.pop_front();
    }
  }

  int dropped_pose_events() const { return dropped_pose_events_; }
  int deferred() const { return deferred_; }

 private:
  EventQueue& queue_;
  std::deque<odometry::OdometryEvent> held_;
  int dropped_pose_events_ = 0;
  int deferred_ = 0;
};

// GCC 12 reports a null dereference inside std::optional<std::variant<…>>'s destructor
// as TryPop's result is destroyed (a known false positive of -Wnull-dereference).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
// When the mapping thread must not train: the system sheds load (level 1 and up), or the
// densification is behind and comes first. Written by the tracking thread once per frame.
struct MapperHold {
  std::atomic<int> shed_level{0};
  std::atomic<bool> densification_behind{false};
};

// The mapping thread's body while frames arrive: events as they come, one training
// iteration in between, none while the system sheds load or the densification is behind.
// Events are received, not handled: their seeding passes run at the next training step, so
// a thread that falls behind pays one pass per keyframe for the updates it finds queued
// (Mapper::Receive).
void RunMapperLoop(SlamParts& parts, EventQueue& events, const MapperHold& hold,
                   MapperProgress& progress, double* paused_s, double* yielded_s) {
  mapping::Mapper& mapper = parts.mapper;
  for (;;) {
    while (std::optional<odometry::OdometryEvent> event = events.TryPop()) {
      mapper.Receive(*event);
    }
    if (events.closed() && events.size() == 0) break;  // the tracker has finished
    const bool shedding = hold.shed_level.load(std::memory_order_relaxed) >= kShedMapper;
    if (shedding || hold.densification_behind.load(std::memory_order_relaxed)) {
      // Sleeping (not spinning) frees the core, so the kernel can move a starved
      // densification thread onto it.
      Stopwatch paused;
      if (std::optional<odometry::OdometryEvent> event = events.PopFor(5ms)) {
        mapper.Receive(*event);
      }
      *(shedding ? paused_s : yielded_s) += paused.ElapsedSeconds();
      continue;
    }
    if (mapper.TrainStep()) {
      progress.Publish(mapper);
      parts.OfferLiveMap(mapper);
      continue;
    }
    // Nothing to train on yet: wait for the next event.
    if (std::optional<odometry::OdometryEvent> event = events.PopFor(20ms)) {
      mapper.Receive(*event);
    }
  }
  mapper.SeedPending();  // the last keyframes' final passes
  progress.Publish(mapper);
  parts.OfferLiveMap(mapper);
}
#pragma GCC diagnostic pop

}  // namespace

void RunThreaded(SlamParts& parts, ProgressReporter* progress) {
  const SlamConfig& config = parts.config;
  SlamRunResult& result = parts.result;
  BoundedQueue<TimedFrame> frames(static_cast<std::size_t>(config.run.frame_queue));
  EventQueue events(static_cast<std::size_t>(config.run.event_queue));
  MapperHold mapper_hold;
  MapperProgress mapper_progress;
  std::exception_ptr reader_error, mapper_error;

  // Reader → tracker: a bounded queue; in real time a frame that finds it full is dropped.
  std::jthread reader_thread([&] {
    try {
      parts.reader.Run([&](TimedFrame frame) {
        if (!parts.options.realtime) return frames.Push(std::move(frame));
        if (frame.on_demand) {
          // The clock is held: the frame is due once the tracker has taken the last one.
          if (!frames.WaitUntilEmpty()) return false;
          frame.released = SteadyClock::now();
          return frames.Push(std::move(frame));
        }
        if (!frames.TryPush(std::move(frame))) ++parts.counts.dropped;
        return !frames.closed();
      });
    } catch (...) {
      reader_error = std::current_exception();
    }
    // Read after the join; the preload is reported on its own (playback.preload_s).
    result.cpu.reader_s = ThreadCpuSeconds() - parts.reader.preload_cpu_s();
    frames.Close();
  });
  std::jthread mapper_thread([&] {
    SetThisThreadsPriority(config.run.mapper_priority);
    try {
      if (config.run.mapper_threads > 0) {
        parts.mapper.SetRenderThreads(config.run.mapper_threads, config.run.mapper_priority);
      }
      RunMapperLoop(parts, events, mapper_hold, mapper_progress, &result.mapper_paused_s,
                    &result.mapper_yielded_s);
    } catch (...) {
      mapper_error = std::current_exception();
    }
    result.cpu.mapping_s = ThreadCpuSeconds();  // read after the join
    events.Close();                             // the tracker's posts fail fast from now on
  });
  // If tracking throws, the queues are closed before the threads are joined (members are
  // destroyed in reverse order), so neither thread stays blocked.
  struct CloseOnExit {
    BoundedQueue<TimedFrame>& frames;
    EventQueue& events;
    ~CloseOnExit() {
      frames.Close();
      events.Close();
    }
  } close_on_exit{frames, events};

  const double cpu_start = ThreadCpuSeconds();
  LoadShedding shedding(config.run.shedding);
  EventPipe pipe(events);
  std::vector<odometry::OdometryEvent> out;
  auto post_events = [&] {
    parts.CollectPoints(out);
    for (odometry::OdometryEvent& event : out) pipe.Post(std::move(event));
    out.clear();
  };
  Stopwatch stream;
  while (std::optional<TimedFrame> timed = frames.Pop()) {
    if (parts.Stopped()) break;
    // Real time: until a segment starts no frame can be tracked; the initializer, which
    // costs more than a frame period on a slow CPU, takes the newest frame and passes over
    // older ones (DSO's live wrappers keep a camera queue of one frame for the same reason).
    if (config.run.initializer_takes_newest && parts.options.realtime &&
        parts.odometry.initializing() && frames.size() > 0) {
      ++result.initializer_skipped_frames;
      continue;
    }
    const int level = shedding.Update(static_cast<int>(frames.size()));
    mapper_hold.shed_level.store(level, std::memory_order_relaxed);
    parts.odometry.SetBackEndBudget(BackEndBudgetAt(level));
    mapper_hold.densification_behind.store(parts.options.realtime &&
                                               config.run.mapper_yields_to_densification &&
                                               parts.odometry.back_end_stats().densification_behind,
                                           std::memory_order_relaxed);
    Stopwatch busy;
    const int frame_id = timed->frame->id;
    const double timestamp = timed->frame->timestamp;
    const FramePtr frame = parts.options.live != nullptr ? timed->frame : nullptr;
    parts.odometry.AddFrame(std::move(timed->frame), &out);
    // The playback clock stands while a segment starts (run.hold_clock_while_initializing).
    parts.initializing.store(parts.odometry.starting_segment(), std::memory_order_release);
    parts.OfferLiveFrame(out, frame);
    post_events();
    result.tracking_s += busy.ElapsedSeconds();
    parts.latencies.push_back(
        {frame_id, timestamp,
         std::chrono::duration<double, std::milli>(SteadyClock::now() - timed->released).count(),
         timed->on_demand});
    ++result.frames_tracked_in;
    parts.OfferLiveStats(level, mapper_progress.iterations.load(),
                         mapper_progress.gaussians.load());
    if (progress != nullptr) {
      const double rate =
          mapper_progress.iterations.load() / std::max(1e-3, stream.ElapsedSeconds());
      progress->Update(result.frames_tracked_in, ProgressText(parts, mapper_progress, rate, level));
    }
  }
  frames.Close();  // wakes a reader blocked on a full queue after a stop
  reader_thread.join();
  mapper_hold.shed_level.store(0, std::memory_order_relaxed);
  mapper_hold.densification_behind.store(false, std::memory_order_relaxed);
  parts.odometry.SetBackEndBudget({});
  parts.odometry.Finish(&out);  // waits for the back end
  post_events();
  pipe.FlushBlocking();
  result.stream_s = stream.ElapsedSeconds();
  result.cpu.tracking_s = ThreadCpuSeconds() - cpu_start;
  events.Close();
  mapper_thread.join();
  result.dropped_events = pipe.dropped_pose_events();
  result.deferred_events = pipe.deferred();
  result.shedding = shedding.stats();
  if (reader_error) std::rethrow_exception(reader_error);
  if (mapper_error) std::rethrow_exception(mapper_error);
  // The stream has ended: the final iterations run here (normal class) on every core.
  RunFinalIterations(parts, config.run.final_threads);
}

}  // namespace mgso::system::detail
