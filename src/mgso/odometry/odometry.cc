#include "mgso/odometry/odometry.h"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

#include "mgso/odometry/back_end/catch_up.h"
#include "mgso/util/bounded_queue.h"
#include "mgso/util/error.h"

namespace mgso::odometry {

// The back-end thread: pops tracked frames, runs the WindowBackEnd, and posts its outputs.
// It never makes the tracker wait, and catches up when behind as DSO's mapping thread does
// (CatchUpRule: traces skipped, in real time only the newest frame made a keyframe). The
// densification runs after it on the point stage's thread (point_stage.h), which posts the
// completed keyframe events here too; it is throttled when the system sheds load, and the
// window's point budget shrinks at the last shedding level (BackEndBudget).
struct Odometry::Worker {
  struct Message {
    BackEndInput input;
    bool end_segment = false;
  };
  Worker(WindowBackEnd* window_back_end, bool real_time, const std::string& point_thread_priority)
      : back_end(window_back_end), realtime(real_time), inputs(256) {
    // The reference goes to the tracker as soon as the window optimization is done.
    back_end->SetReferenceSink([this](TrackingReference reference) {
      BackEndOutput output;
      output.reference = std::move(reference);
      Post(std::move(output), /*processed=*/false);
    });
    // The densification's completed events, in order, whenever they are ready.
    back_end->StartPointThread(
        [this](std::vector<OdometryEvent> events) {
          BackEndOutput output;
          output.events = std::move(events);
          Post(std::move(output), /*processed=*/false);
        },
        realtime, point_thread_priority);
    thread = std::thread([this] { Run(); });
  }
  ~Worker() { Stop(); }
  // Joins the back end, then lets the point stage finish what is queued (its last events
  // land in `outputs`). Afterwards the back end runs inline again.
  void Stop() {
    inputs.Close();
    if (thread.joinable()) thread.join();
    back_end->StopPointThread();
    back_end->SetReferenceSink(nullptr);  // references come back in Process's output again
  }

  // An exception ends the thread; the tracking thread rethrows it (Rethrow).
  void Run() {
    try {
      Loop();
    } catch (...) {
      std::lock_guard lock(mutex);
      error = std::current_exception();
      pending = 0;
    }
    changed.notify_all();
    inputs.Close();
    cpu_s = ThreadCpuSeconds();  // read after the join
  }

  void Rethrow() {
    std::lock_guard lock(mutex);
    if (error) std::rethrow_exception(error);
  }

  void Loop() {
    CatchUpRule catch_up(realtime);
    while (std::optional<Message> message = inputs.Pop()) {
      BackEndOutput output;
      const std::size_t behind = inputs.size();
      if (message->end_segment) {
        catch_up.EndSegment();
        back_end->EndSegment(&output.events);
      } else {
        BackEndInput& input = message->input;
        const CatchUpRule::Step step =
            catch_up.Next(input.is_keyframe, input.initialization != nullptr, behind);
        input.is_keyframe = step.keyframe;
        if (step.demoted) stats.demoted_keyframes.fetch_add(1, std::memory_order_relaxed);
        if (step.process) {
          output = back_end->Process(input, Budget());
        } else {
          stats.skipped_traces.fetch_add(1, std::memory_order_relaxed);
        }
      }
      Post(std::move(output), /*processed=*/true);
    }
  }

  BackEndBudget Budget() {
    BackEndBudget budget;
    {
      std::lock_guard lock(mutex);
      budget = system_budget;
    }
    if (!budget.densify) stats.throttled_frames.fetch_add(1, std::memory_order_relaxed);
    if (budget.point_scale < 1.0) {
      stats.reduced_budget_frames.fetch_add(1, std::memory_order_relaxed);
    }
    return budget;
  }

  void Post(BackEndOutput output, bool processed) {
    {
      std::lock_guard lock(mutex);
      outputs.push_back(std::move(output));
      if (processed) --pending;
    }
    changed.notify_all();
  }

  void Push(Message message) {
    {
      std::lock_guard lock(mutex);
      ++pending;
    }
    if (!inputs.Push(std::move(message))) {  // closed: the thread has failed
      std::lock_guard lock(mutex);
      --pending;
    }
  }

  WindowBackEnd* back_end;
  const bool realtime;
  BoundedQueue<Message> inputs;
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<BackEndOutput> outputs;  // guarded by mutex
  int pending = 0;                    // guarded by mutex: messages not yet processed
  std::exception_ptr error;           // guarded by mutex
  BackEndBudget system_budget;        // guarded by mutex: the system's load shedding
  struct {
    std::atomic<int> demoted_keyframes{0};
    std::atomic<int> skipped_traces{0};
    std::atomic<int> throttled_frames{0};
    std::atomic<int> reduced_budget_frames{0};
  } stats;
  double cpu_s = 0.0;
  std::thread thread;
};

Odometry::Odometry(const OdometryOptions& options, PhotometricMode mode, bool threaded,
                   std::unique_ptr<KeyframePointExtension> extension, bool realtime)
    : options_(options),
      mode_(mode),
      threaded_(threaded),
      tracker_(options, mode),
      back_end_(std::make_unique<WindowBackEnd>(options, mode, std::move(extension))) {
  if (threaded_) {
    worker_ = std::make_unique<Worker>(back_end_.get(), realtime, options.point_thread_priority);
  }
}

Odometry::~Odometry() = default;

void Odometry::HandleBackEndOutput(BackEndOutput output, std::vector<OdometryEvent>* events) {
  for (OdometryEvent& event : output.events) events->push_back(std::move(event));
  if (output.initialization_failed) {
    tracker_.RestartSegment();
  } else if (output.reference) {
    tracker_.SetReference(std::move(*output.reference));
  }
}

void Odometry::DrainWorker(std::vector<OdometryEvent>* events, bool wait_for_reference) {
  worker_->Rethrow();
  std::unique_lock lock(worker_->mutex);
  while (true) {
    while (!worker_->outputs.empty()) {
      BackEndOutput output = std::move(worker_->outputs.front());
      worker_->outputs.pop_front();
      lock.unlock();
      HandleBackEndOutput(std::move(output), events);
      lock.lock();
    }
    // Waiting: for a reference while the tracker has none or its pending keyframe's.
    const bool waiting = wait_for_reference &&
                         (!tracker_.has_reference() || tracker_.keyframe_pending()) &&
                         worker_->pending > 0 && worker_->error == nullptr;
    if (!waiting) return;
    worker_->changed.wait(lock, [&] { return !worker_->outputs.empty() || worker_->pending == 0; });
  }
}

void Odometry::AddFrame(std::shared_ptr<const PreparedFrame> frame,
                        std::vector<OdometryEvent>* events) {
  MGSO_CHECK(frame != nullptr, "null frame");
  MGSO_CHECK(!finished_, "AddFrame after Finish");
  if (threaded_) {
    DrainWorker(events, /*wait_for_reference=*/false);
    const bool first = options_.wait_for_first_reference && tracker_.provisional_reference();
    if (first || tracker_.ReferenceStale(options_.wait_for_keyframe_flow_score)) {
      Stopwatch waited;
      DrainWorker(events, /*wait_for_reference=*/true);
      ++(first ? first_reference_waits_ : stale_reference_waits_);
      (first ? first_reference_wait_s_ : stale_reference_wait_s_) += waited.ElapsedSeconds();
    }
  }
  TrackStep step = tracker_.Track(frame);
  events->push_back(step.pose);
  if (step.segment_ended) events->push_back(SegmentStartEvent{tracker_.segment(), frame->id});
  if (!threaded_) {
    if (step.segment_ended) back_end_->EndSegment(events);
    if (step.to_back_end) HandleBackEndOutput(back_end_->Process(*step.to_back_end), events);
    return;
  }
  if (step.segment_ended) worker_->Push({BackEndInput{}, true});
  if (step.to_back_end) worker_->Push({std::move(*step.to_back_end), false});
  // A new segment's next frame waits for the back end's first reference
  // (wait_for_first_reference) or tracks against the initializer's at once (DSO).
}

void Odometry::Finish(std::vector<OdometryEvent>* events) {
  if (finished_) return;
  finished_ = true;
  if (threaded_) {
    {
      std::unique_lock lock(worker_->mutex);
      worker_->changed.wait(lock,
                            [&] { return worker_->pending == 0 || worker_->error != nullptr; });
    }
    worker_->Rethrow();
    worker_->Stop();  // joins both threads; the back end is ours again
    DrainWorker(events, false);
    if (std::exception_ptr error = back_end_->point_stage_error()) std::rethrow_exception(error);
    BackEndStats stats = back_end_stats();
    stats.cpu_s = worker_->cpu_s;
    stats.points_cpu_s = back_end_->point_stage_stats().cpu_s;
    worker_.reset();
    final_back_end_stats_ = stats;
  }
  back_end_->EndSegment(events);
}

std::vector<TrajectoryEntry> Odometry::Trajectory() const {
  // The back end's keyframe list is the truth about which frames are keyframes (it may have
  // made a newer frame the keyframe than the one the tracker asked for, or finished a
  // segment after the tracker had moved on); a keyframe's pose is its window pose.
  const auto& keyframes = back_end_->keyframes();
  std::map<std::pair<int, int>, int> keyframe_of_frame;  // (segment, frame id) -> keyframe
  std::map<int, std::vector<int>> keyframes_of_segment;
  for (int k = 0; k < static_cast<int>(keyframes.size()); ++k) {
    keyframe_of_frame[{keyframes[k].segment, keyframes[k].frame_id}] = k;
    keyframes_of_segment[keyframes[k].segment].push_back(k);
  }
  std::vector<TrajectoryEntry> out;
  for (const FrameRecord& r : tracker_.frames()) {
    if (!r.tracked) continue;
    const auto own = keyframe_of_frame.find({r.segment, r.frame_id});
    if (own != keyframe_of_frame.end()) {
      out.push_back({r.frame_id, r.timestamp, r.segment, true,
                     keyframes[own->second].world_from_cam, keyframes[own->second].brightness});
      continue;
    }
    int reference = r.reference_keyframe;
    if (reference < 0) {  // a segment's first keyframes, never confirmed to the tracker
      const auto segment = keyframes_of_segment.find(r.segment);
      const std::size_t index = reference == kFirstKeyframePlaceholder ? 0 : 1;
      if (segment == keyframes_of_segment.end() || segment->second.size() <= index) continue;
      reference = segment->second[index];
    }
    if (reference >= static_cast<int>(keyframes.size())) continue;
    out.push_back({r.frame_id,
                   r.timestamp,
                   r.segment,
                   false,
                   keyframes[reference].world_from_cam * r.ref_from_frame,
                   {true, r.timed, r.exposure, r.brightness.a, r.brightness.b}});
  }
  return out;
}

std::vector<TrajectoryEntry> Odometry::KeyframeTrajectory() const {
  std::vector<TrajectoryEntry> out;
  for (const WindowBackEnd::KeyframeRecord& k : back_end_->keyframes()) {
    out.push_back({k.frame_id, k.timestamp, k.segment, true, k.world_from_cam, k.brightness});
  }
  return out;
}

void Odometry::SetBackEndBudget(const BackEndBudget& budget) {
  if (worker_ == nullptr) return;
  std::lock_guard lock(worker_->mutex);
  worker_->system_budget = budget;
}

BackEndStats Odometry::back_end_stats() const {
  BackEndStats s;
  if (worker_ != nullptr) {
    s.demoted_keyframes = worker_->stats.demoted_keyframes.load(std::memory_order_relaxed);
    s.skipped_traces = worker_->stats.skipped_traces.load(std::memory_order_relaxed);
    s.throttled_frames = worker_->stats.throttled_frames.load(std::memory_order_relaxed);
    s.reduced_budget_frames = worker_->stats.reduced_budget_frames.load(std::memory_order_relaxed);
    const PointStageStats points = back_end_->point_stage_stats();
    s.skipped_point_traces = points.skipped_traces;
    s.throttled_point_events = points.throttled_events;
    s.densification_behind = points.behind;
  } else {
    s = final_back_end_stats_;
  }
  s.stale_reference_waits = stale_reference_waits_;
  s.stale_reference_wait_s = stale_reference_wait_s_;
  s.first_reference_waits = first_reference_waits_;
  s.first_reference_wait_s = first_reference_wait_s_;
  return s;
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
    s.active_points = back_end_->active_points();
    s.window_size = back_end_->window_size();
  }
  return s;
}

TimingStats Odometry::timing() const {
  TimingStats merged = tracker_.timing();
  if (!threaded_ || finished_) {
    merged.Merge(back_end_->timing());
    merged.Merge(back_end_->point_timing());
  }
  return merged;
}

}  // namespace mgso::odometry
