#include "mgso/odometry/odometry.h"

#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "mgso/util/bounded_queue.h"
#include "mgso/util/error.h"

namespace mgso::odometry {

// The mapping thread: pops tracked frames, runs the LocalMapper, and posts its outputs.
struct Odometry::Worker {
  struct Message {
    MapperInput input;
    bool end_segment = false;
  };
  explicit Worker(LocalMapper* local_mapper) : mapper(local_mapper), inputs(256) {
    thread = std::thread([this] { Run(); });
  }
  ~Worker() {
    inputs.Close();
    if (thread.joinable()) thread.join();
  }

  void Run() {
    while (std::optional<Message> message = inputs.Pop()) {
      MapperOutput output;
      if (message->end_segment) {
        mapper->EndSegment(&output.events);
      } else if (!message->input.is_keyframe && message->input.initialization == nullptr &&
                 inputs.size() > 3) {
        // Behind: skip tracing this non-keyframe to catch up (DSO's needToKetchupMapping).
      } else {
        // A little behind: the extension's points (never used for poses) wait.
        output = mapper->Process(message->input, /*with_extension=*/inputs.size() <= 1);
      }
      {
        std::lock_guard lock(mutex);
        outputs.push_back(std::move(output));
        --pending;
      }
      changed.notify_all();
    }
  }

  void Push(Message message) {
    {
      std::lock_guard lock(mutex);
      ++pending;
    }
    inputs.Push(std::move(message));
  }

  LocalMapper* mapper;
  BoundedQueue<Message> inputs;
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<MapperOutput> outputs;  // guarded by mutex
  int pending = 0;                   // guarded by mutex: messages not yet processed
  std::thread thread;
};

Odometry::Odometry(const OdometryOptions& options, PhotometricMode mode, bool threaded,
                   std::unique_ptr<KeyframePointExtension> extension)
    : options_(options),
      mode_(mode),
      threaded_(threaded),
      tracker_(options, mode),
      mapper_(std::make_unique<LocalMapper>(options, mode, std::move(extension))) {
  if (threaded_) worker_ = std::make_unique<Worker>(mapper_.get());
}

Odometry::~Odometry() = default;

void Odometry::HandleMapperOutput(MapperOutput output, std::vector<OdometryEvent>* events) {
  for (OdometryEvent& event : output.events) events->push_back(std::move(event));
  if (output.initialization_failed) {
    tracker_.RestartSegment();
  } else if (output.reference) {
    tracker_.SetReference(std::move(*output.reference));
  }
}

void Odometry::DrainWorker(std::vector<OdometryEvent>* events, bool wait_for_reference) {
  std::unique_lock lock(worker_->mutex);
  while (true) {
    while (!worker_->outputs.empty()) {
      MapperOutput output = std::move(worker_->outputs.front());
      worker_->outputs.pop_front();
      lock.unlock();
      HandleMapperOutput(std::move(output), events);
      lock.lock();
    }
    const bool waiting = wait_for_reference && !tracker_.has_reference() && worker_->pending > 0;
    if (!waiting) return;
    worker_->changed.wait(lock, [&] { return !worker_->outputs.empty() || worker_->pending == 0; });
  }
}

void Odometry::AddFrame(std::shared_ptr<const PreparedFrame> frame,
                        std::vector<OdometryEvent>* events) {
  MGSO_CHECK(frame != nullptr, "null frame");
  MGSO_CHECK(!finished_, "AddFrame after Finish");
  if (threaded_) DrainWorker(events, /*wait_for_reference=*/false);
  TrackStep step = tracker_.Track(frame);
  events->push_back(step.pose);
  if (step.segment_ended) events->push_back(SegmentStartEvent{tracker_.segment(), frame->id});
  if (!threaded_) {
    if (step.segment_ended) mapper_->EndSegment(events);
    if (step.to_mapper) HandleMapperOutput(mapper_->Process(*step.to_mapper), events);
    return;
  }
  if (step.segment_ended) worker_->Push({MapperInput{}, true});
  if (step.to_mapper) worker_->Push({std::move(*step.to_mapper), false});
  // Tracking cannot start a segment without its first reference: wait for it (once per
  // segment); otherwise never wait.
  if (step.awaiting_reference) DrainWorker(events, /*wait_for_reference=*/true);
}

void Odometry::Finish(std::vector<OdometryEvent>* events) {
  if (finished_) return;
  finished_ = true;
  if (threaded_) {
    {
      std::unique_lock lock(worker_->mutex);
      worker_->changed.wait(lock, [&] { return worker_->pending == 0; });
    }
    DrainWorker(events, false);
    worker_.reset();  // joins the thread; the mapper is ours again
  }
  mapper_->EndSegment(events);
}

std::vector<TrajectoryEntry> Odometry::Trajectory() const {
  const auto& keyframes = mapper_->keyframes();
  std::vector<TrajectoryEntry> out;
  for (const FrameRecord& r : tracker_.frames()) {
    if (!r.tracked || r.reference_keyframe < 0 ||
        r.reference_keyframe >= static_cast<int>(keyframes.size())) {
      continue;
    }
    out.push_back({r.frame_id, r.timestamp, r.segment, r.is_keyframe,
                   keyframes[r.reference_keyframe].world_from_cam * r.ref_from_frame});
  }
  return out;
}

std::vector<TrajectoryEntry> Odometry::KeyframeTrajectory() const {
  std::vector<TrajectoryEntry> out;
  for (const LocalMapper::KeyframeRecord& k : mapper_->keyframes()) {
    out.push_back({k.frame_id, k.timestamp, k.segment, true, k.world_from_cam});
  }
  return out;
}

OdometryStats Odometry::stats() const {
  OdometryStats s;
  s.frames = static_cast<int>(tracker_.frames().size());
  s.tracked_frames = tracker_.tracked_frames();
  for (const FrameRecord& r : tracker_.frames()) s.keyframes += r.is_keyframe ? 1 : 0;
  s.segments = tracker_.segment() + 1;
  s.lost = tracker_.lost();
  s.failed_initializations = tracker_.failed_initializations();
  if (!threaded_ || finished_) {
    s.active_points = mapper_->active_points();
    s.window_size = mapper_->window_size();
  }
  return s;
}

TimingStats Odometry::timing() const {
  TimingStats merged = tracker_.timing();
  if (!threaded_ || finished_) merged.Merge(mapper_->timing());
  return merged;
}

}  // namespace mgso::odometry
