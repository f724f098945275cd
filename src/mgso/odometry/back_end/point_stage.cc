#include "mgso/odometry/back_end/point_stage.h"

#include "mgso/util/error.h"
#include "mgso/util/thread_priority.h"

namespace mgso::odometry {
namespace {

// Room for a few keyframes' commands; a full queue makes the back end wait (offline), which
// the real-time rules keep from happening there.
constexpr std::size_t kQueueCapacity = 512;

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};

}  // namespace

KeyframeView ViewOf(const Keyframe& keyframe) {
  return {keyframe.id, keyframe.frame_id, keyframe.frame, keyframe.cam_from_world(),
          keyframe.brightness()};
}

PointStage::PointStage(std::unique_ptr<KeyframePointExtension> extension)
    : extension_(std::move(extension)) {}

PointStage::~PointStage() { StopThread(); }

void PointStage::Submit(PointCommand command, std::vector<OdometryEvent>* events) {
  if (queue_ == nullptr) {
    Run(command, 0, events);
    return;
  }
  const std::int64_t step = steps_.load(std::memory_order_relaxed);
  // Real time: a stage far behind gets no more traces queued, so that it holds a bounded
  // number of frames beyond the window's. An empty queue is never behind.
  if (realtime_ && std::holds_alternative<PointFrameCommand>(command) && queue_->size() > 0 &&
      step - done_step_.load(std::memory_order_relaxed) > kQueuedTraceBacklog) {
    skipped_traces_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  queued_.fetch_add(1, std::memory_order_relaxed);
  if (!queue_->Push({std::move(command), step})) {
    // Closed by the thread after an error.
    MGSO_CHECK(error_ != nullptr, "point stage used after StopThread");
    std::rethrow_exception(error_);
  }
}

void PointStage::StartThread(Sink sink, bool realtime, const std::string& priority) {
  if (extension_ == nullptr || queue_ != nullptr) return;
  sink_ = std::move(sink);
  realtime_ = realtime;
  stopping_.store(false, std::memory_order_relaxed);
  queue_ = std::make_unique<BoundedQueue<Queued>>(kQueueCapacity);
  thread_ = std::thread([this, priority] {
    SetThisThreadsPriority(priority);
    Loop();
  });
}

void PointStage::StopThread() {
  if (queue_ == nullptr) return;
  // The thread stops after its current command and the caller runs what is left: at a low
  // scheduling class the thread may get almost no CPU (SCHED_IDLE behind another process's
  // busy core), and the stream's end must not wait for it.
  stopping_.store(true, std::memory_order_relaxed);
  queue_->Close();
  if (thread_.joinable()) thread_.join();
  if (error_ == nullptr) {
    try {
      std::vector<OdometryEvent> events;
      while (std::optional<Queued> queued = queue_->TryPop()) {
        Run(queued->command, steps_.load(std::memory_order_relaxed) - queued->step, &events);
      }
      if (!events.empty()) sink_(std::move(events));
    } catch (...) {
      error_ = std::current_exception();
    }
  }
  queue_.reset();
  queued_.store(0, std::memory_order_relaxed);
  sink_ = nullptr;
}

std::exception_ptr PointStage::error() const { return error_; }

PointStageStats PointStage::stats() const {
  const bool behind =
      queued_.load(std::memory_order_relaxed) > 0 &&
      steps_.load(std::memory_order_relaxed) - done_step_.load(std::memory_order_relaxed) >
          kTraceBacklog;
  return {skipped_traces_.load(std::memory_order_relaxed),
          throttled_events_.load(std::memory_order_relaxed), queue_ == nullptr ? cpu_s_ : 0.0,
          behind};
}

void PointStage::Loop() {
  try {
    std::vector<OdometryEvent> events;
    while (!stopping_.load(std::memory_order_relaxed)) {
      std::optional<Queued> queued = queue_->Pop();
      if (!queued) break;
      Run(queued->command, steps_.load(std::memory_order_relaxed) - queued->step, &events);
      done_step_.store(queued->step, std::memory_order_relaxed);
      queued_.fetch_sub(1, std::memory_order_relaxed);
      if (!events.empty()) {
        sink_(std::move(events));
        events.clear();
      }
    }
  } catch (...) {
    error_ = std::current_exception();
    queue_->Close();
  }
  cpu_s_ = ThreadCpuSeconds();  // read after the join
}

void PointStage::Run(PointCommand& command, std::int64_t behind,
                     std::vector<OdometryEvent>* events) {
  const bool throttle = realtime_ && behind > kThrottleBacklog;
  std::visit(Overloaded{
                 [&](PointFrameCommand& c) {
                   if (extension_ == nullptr) return;
                   if (realtime_ && behind > kTraceBacklog) {
                     skipped_traces_.fetch_add(1, std::memory_order_relaxed);
                     return;
                   }
                   ScopedTimer timer(timing_, "points_trace");
                   extension_->OnFrame(c.window, *c.frame, c.cam_from_world, c.brightness);
                 },
                 [&](PointKeyframeCommand& c) {
                   if (extension_ == nullptr) return;
                   ScopedTimer timer(timing_, "points_keyframe");
                   extension_->OnKeyframe(c.window, c.taken);
                 },
                 [&](PointEventCommand& c) {
                   if (extension_ != nullptr) {
                     const bool throttled = c.throttled || throttle;
                     if (throttled) throttled_events_.fetch_add(1, std::memory_order_relaxed);
                     extension_->SetThrottled(throttled);
                   }
                   Complete(c, events);
                 },
                 [&](PointFinalCommand& c) {
                   if (extension_ != nullptr) {
                     {
                       ScopedTimer timer(timing_, "points_finalize");
                       extension_->FinalizeKeyframe(c.window, c.slot);
                     }
                     ScopedTimer timer(timing_, "points_final");
                     extension_->AddPoints(c.window[static_cast<std::size_t>(c.slot)], true,
                                           &c.event.points);
                     extension_->Forget(c.event.keyframe_id);
                   }
                   events->push_back(std::move(c.event));
                 },
             },
             command);
}

void PointStage::Complete(PointEventCommand& command, std::vector<OdometryEvent>* events) {
  if (extension_ != nullptr) {
    ScopedTimer timer(timing_, "points_update");
    if (auto* keyframe = std::get_if<KeyframeEvent>(&command.event)) {
      extension_->AddPoints(command.keyframes.at(0), false, &keyframe->points);
    } else if (auto* update = std::get_if<WindowUpdateEvent>(&command.event)) {
      MGSO_CHECK(update->keyframes.size() == command.keyframes.size(),
                 "window update and views differ in size");
      for (std::size_t i = 0; i < update->keyframes.size(); ++i) {
        extension_->AddPoints(command.keyframes[i], false, &update->keyframes[i].points);
      }
    }
  }
  events->push_back(std::move(command.event));
}

}  // namespace mgso::odometry
