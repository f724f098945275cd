#include "mgso/odometry/back_end/point_stage.h"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace mgso::odometry {
namespace {

// Records every call and adds one point per AddPoints whose depth encodes the call order,
// so that two runs agree only if the calls came in the same order with the same views.
class RecordingExtension final : public KeyframePointExtension {
 public:
  struct Log {
    std::mutex mutex;
    std::vector<std::string> calls;
    std::condition_variable released;
    bool gate_open = true;  // OnFrame blocks while false
    int entered = 0;        // OnFrame calls begun
  };
  explicit RecordingExtension(Log* log) : log_(log) {}

  void OnFrame(std::span<const KeyframeView> window, const PreparedFrame& frame, const SE3d&,
               const AffineBrightness&) override {
    std::unique_lock lock(log_->mutex);
    ++log_->entered;
    log_->released.notify_all();
    log_->released.wait(lock, [&] { return log_->gate_open; });
    log_->calls.push_back("frame " + std::to_string(frame.id) + " window " +
                          std::to_string(window.size()));
  }
  void OnKeyframe(std::span<const KeyframeView> window, std::span<const Vec2f> taken) override {
    Add("keyframe " + std::to_string(window.back().id) + " taken " + std::to_string(taken.size()));
  }
  void FinalizeKeyframe(std::span<const KeyframeView> window, int slot) override {
    Add("finalize " + std::to_string(window[static_cast<std::size_t>(slot)].id));
  }
  void AddPoints(const KeyframeView& keyframe, bool final,
                 std::vector<KeyframePoint>* points) override {
    KeyframePoint p;
    p.idepth = static_cast<float>(++added_);
    p.u = static_cast<float>(keyframe.cam_from_world.translation().x());
    p.source = KeyframePoint::Source::kExtra;
    points->push_back(p);
    Add(std::string(final ? "final " : "points ") + std::to_string(keyframe.id) +
        (throttled_ ? " throttled" : ""));
  }
  void Forget(int id) override { Add("forget " + std::to_string(id)); }
  void SetThrottled(bool throttled) override { throttled_ = throttled; }
  void Throw() { throw_on_keyframe_ = true; }

 private:
  void Add(std::string call) {
    if (throw_on_keyframe_ && call.starts_with("keyframe")) throw std::runtime_error("boom");
    std::lock_guard lock(log_->mutex);
    log_->calls.push_back(std::move(call));
  }
  Log* log_;
  int added_ = 0;
  bool throttled_ = false;
  bool throw_on_keyframe_ = false;
};

KeyframeView View(int id) {
  auto frame = std::make_shared<PreparedFrame>();
  frame->id = 100 + id;
  return {id, 100 + id, frame, SE3d(SO3d(), Vec3d(id, 0, 0)), {}};
}

// A back end's worth of commands for two keyframes, the first then leaving the window.
std::vector<PointCommand> Script() {
  const std::vector<KeyframeView> one = {View(0)};
  const std::vector<KeyframeView> two = {View(0), View(1)};
  std::vector<PointCommand> script;
  script.push_back(PointKeyframeCommand{one, {Vec2f(1, 2)}});
  KeyframeEvent first;
  first.keyframe_id = 0;
  first.points.resize(3);
  script.push_back(PointEventCommand{first, one, false});
  for (int f = 1; f <= 3; ++f) {
    auto frame = std::make_shared<PreparedFrame>();
    frame->id = 100 + f;
    script.push_back(PointFrameCommand{one, frame, SE3d(), {}});
  }
  script.push_back(PointKeyframeCommand{two, {Vec2f(1, 2), Vec2f(3, 4)}});
  WindowUpdateEvent update;
  update.keyframes.resize(2);
  update.keyframes[0].keyframe_id = 0;
  update.keyframes[1].keyframe_id = 1;
  script.push_back(PointEventCommand{update, two, true});
  KeyframeFinalEvent final_event;
  final_event.keyframe_id = 0;
  final_event.points.resize(2);
  script.push_back(PointFinalCommand{two, 0, final_event});
  return script;
}

std::vector<std::vector<KeyframePoint>> PointsOf(const std::vector<OdometryEvent>& events) {
  std::vector<std::vector<KeyframePoint>> out;
  for (const OdometryEvent& event : events) {
    if (const auto* k = std::get_if<KeyframeEvent>(&event)) out.push_back(k->points);
    if (const auto* u = std::get_if<WindowUpdateEvent>(&event)) {
      for (const auto& e : u->keyframes) out.push_back(e.points);
    }
    if (const auto* f = std::get_if<KeyframeFinalEvent>(&event)) out.push_back(f->points);
  }
  return out;
}

// The events a threaded stage posts (read after StopThread).
struct Collected {
  std::mutex mutex;
  std::vector<OdometryEvent> events;
  PointStage::Sink Sink() {
    return [this](std::vector<OdometryEvent> out) {
      std::lock_guard lock(mutex);
      for (OdometryEvent& e : out) events.push_back(std::move(e));
    };
  }
};

bool SamePoints(const std::vector<std::vector<KeyframePoint>>& a,
                const std::vector<std::vector<KeyframePoint>>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].size() != b[i].size()) return false;
    for (std::size_t j = 0; j < a[i].size(); ++j) {
      if (a[i][j].idepth != b[i][j].idepth || a[i][j].u != b[i][j].u) return false;
    }
  }
  return true;
}

TEST(PointStage, InlineRunsEachCommandAtOnceInOrder) {
  RecordingExtension::Log log;
  PointStage stage(std::make_unique<RecordingExtension>(&log));
  std::vector<OdometryEvent> events;
  for (PointCommand& c : Script()) stage.Submit(std::move(c), &events);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_TRUE(std::holds_alternative<KeyframeEvent>(events[0]));
  EXPECT_TRUE(std::holds_alternative<WindowUpdateEvent>(events[1]));
  EXPECT_TRUE(std::holds_alternative<KeyframeFinalEvent>(events[2]));
  const std::vector<std::string> expected = {"keyframe 0 taken 1",
                                             "points 0",
                                             "frame 101 window 1",
                                             "frame 102 window 1",
                                             "frame 103 window 1",
                                             "keyframe 1 taken 2",
                                             "points 0 throttled",
                                             "points 1 throttled",
                                             "finalize 0",
                                             "final 0 throttled",
                                             "forget 0"};  // state persists; final ignores it
  EXPECT_EQ(log.calls, expected);
  // The event's own points first, the extension's after them.
  const auto points = PointsOf(events);
  ASSERT_EQ(points.size(), 4u);
  EXPECT_EQ(points[0].size(), 4u);
  EXPECT_EQ(points[3].size(), 3u);
  EXPECT_EQ(points[3].back().source, KeyframePoint::Source::kExtra);
}

// Offline the thread does exactly what inline does: same calls, same events, same order.
TEST(PointStage, ThreadedOfflineMatchesInline) {
  RecordingExtension::Log inline_log;
  PointStage inline_stage(std::make_unique<RecordingExtension>(&inline_log));
  std::vector<OdometryEvent> inline_events;
  for (PointCommand& c : Script()) inline_stage.Submit(std::move(c), &inline_events);

  RecordingExtension::Log log;
  PointStage stage(std::make_unique<RecordingExtension>(&log));
  Collected collected;
  stage.StartThread(collected.Sink(), /*realtime=*/false, "normal");
  std::vector<OdometryEvent> none;
  for (PointCommand& c : Script()) {
    stage.BeginStep();
    stage.Submit(std::move(c), &none);
  }
  EXPECT_TRUE(none.empty());  // threaded: events go to the sink
  stage.StopThread();
  EXPECT_EQ(stage.error(), nullptr);
  EXPECT_EQ(log.calls, inline_log.calls);
  EXPECT_TRUE(SamePoints(PointsOf(collected.events), PointsOf(inline_events)));
  EXPECT_GT(stage.stats().cpu_s, 0.0);
  // Inline again after StopThread.
  std::vector<OdometryEvent> after;
  KeyframeFinalEvent final_event;
  final_event.keyframe_id = 1;
  stage.Submit(PointFinalCommand{{View(1)}, 0, final_event}, &after);
  EXPECT_EQ(after.size(), 1u);
}

// Real time: while the stage is more than kTraceBacklog back-end steps behind it leaves
// traces out and completes events throttled; it never drops an event.
TEST(PointStage, RealTimeSkipsTracesWhenBehindButKeepsEveryEvent) {
  RecordingExtension::Log log;
  log.gate_open = false;  // the first trace blocks: the stage falls behind
  PointStage stage(std::make_unique<RecordingExtension>(&log));
  Collected collected;
  stage.StartThread(collected.Sink(), /*realtime=*/true, "normal");
  std::vector<OdometryEvent> none;
  const std::vector<KeyframeView> one = {View(0)};
  for (int f = 1; f <= 8; ++f) {
    stage.BeginStep();
    auto frame = std::make_shared<PreparedFrame>();
    frame->id = 100 + f;
    stage.Submit(PointFrameCommand{one, frame, SE3d(), {}}, &none);
  }
  stage.BeginStep();
  KeyframeEvent event;
  event.keyframe_id = 0;
  stage.Submit(PointEventCommand{event, one, false}, &none);
  // Let the first trace finish once everything is queued behind it.
  {
    std::lock_guard lock(log.mutex);
    log.gate_open = true;
  }
  log.released.notify_all();
  stage.StopThread();
  // Of the frames queued behind the first, those more than two steps behind the newest when
  // popped were left out (frames 2-6; frame 1 too if the thread popped it only after
  // everything had arrived).
  const PointStageStats stats = stage.stats();
  EXPECT_GE(stats.skipped_traces, 5);
  EXPECT_LE(stats.skipped_traces, 6);
  ASSERT_EQ(collected.events.size(), 1u);
  EXPECT_EQ(log.calls.back(), "points 0");  // one step behind: not throttled
}

// Real time: a stage far behind (here: stuck in a trace) gets no more traces queued beyond
// kQueuedTraceBacklog steps, so the frames it holds stay bounded.
TEST(PointStage, RealTimeQueuesABoundedNumberOfTraces) {
  RecordingExtension::Log log;
  log.gate_open = false;
  PointStage stage(std::make_unique<RecordingExtension>(&log));
  stage.StartThread([](std::vector<OdometryEvent>) {}, /*realtime=*/true, "normal");
  std::vector<OdometryEvent> none;
  const std::vector<KeyframeView> one = {View(0)};
  std::weak_ptr<const PreparedFrame> newest;
  for (int f = 1; f <= 40; ++f) {
    stage.BeginStep();
    auto frame = std::make_shared<PreparedFrame>();
    frame->id = 100 + f;
    newest = frame;
    stage.Submit(PointFrameCommand{one, frame, SE3d(), {}}, &none);
    if (f == 1) {  // until the thread is stuck in frame 1's trace
      std::unique_lock lock(log.mutex);
      log.released.wait(lock, [&] { return log.entered > 0; });
    }
  }
  // Frames 2-8 wait in the queue; 9-40 were not queued.
  EXPECT_EQ(stage.stats().skipped_traces, 40 - static_cast<int>(PointStage::kQueuedTraceBacklog));
  EXPECT_TRUE(newest.expired());
  EXPECT_TRUE(stage.stats().behind);  // what the mapper yields to
  {
    std::lock_guard lock(log.mutex);
    log.gate_open = true;
  }
  log.released.notify_all();
  stage.StopThread();
  EXPECT_EQ(stage.stats().skipped_traces, 39);  // the queued ones are far behind when popped
  EXPECT_FALSE(stage.stats().behind);
}

// "Behind" (PointStageStats::behind) needs both: commands waiting, and the stage more than
// kTraceBacklog back-end steps back. A stage busy with the current step's trace is not
// behind, nor is an idle one however many steps went by without a command.
TEST(PointStage, BehindOnlyWithCommandsQueuedSeveralStepsBack) {
  RecordingExtension::Log log;
  log.gate_open = false;
  PointStage stage(std::make_unique<RecordingExtension>(&log));
  stage.StartThread([](std::vector<OdometryEvent>) {}, /*realtime=*/true, "normal");
  std::vector<OdometryEvent> none;
  const std::vector<KeyframeView> one = {View(0)};
  EXPECT_FALSE(stage.stats().behind);
  stage.BeginStep();
  auto frame = std::make_shared<PreparedFrame>();
  stage.Submit(PointFrameCommand{one, frame, SE3d(), {}}, &none);
  {
    std::unique_lock lock(log.mutex);
    log.released.wait(lock, [&] { return log.entered > 0; });
  }
  EXPECT_FALSE(stage.stats().behind);  // one step: its own
  for (std::int64_t s = 0; s < PointStage::kTraceBacklog; ++s) stage.BeginStep();
  EXPECT_TRUE(stage.stats().behind);  // still in step 1's trace, kTraceBacklog + 1 steps on
  {
    std::lock_guard lock(log.mutex);
    log.gate_open = true;
  }
  log.released.notify_all();
  // Once the trace is done nothing waits: not behind, although no step has a command.
  for (int i = 0; i < 2000 && stage.stats().behind; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_FALSE(stage.stats().behind);
  for (int s = 0; s < 10; ++s) stage.BeginStep();
  EXPECT_FALSE(stage.stats().behind);
  stage.StopThread();
}

TEST(PointStage, AnErrorOfTheThreadReachesTheBackEnd) {
  RecordingExtension::Log log;
  auto extension = std::make_unique<RecordingExtension>(&log);
  extension->Throw();
  PointStage stage(std::move(extension));
  stage.StartThread([](std::vector<OdometryEvent>) {}, /*realtime=*/false, "normal");
  std::vector<OdometryEvent> none;
  stage.Submit(PointKeyframeCommand{{View(0)}, {}}, &none);
  // The thread fails on it and closes its queue; a later Submit rethrows.
  bool thrown = false;
  for (int i = 0; i < 1000 && !thrown; ++i) {
    try {
      stage.Submit(PointKeyframeCommand{{View(0)}, {}}, &none);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    } catch (const std::runtime_error& e) {
      thrown = true;
      EXPECT_STREQ(e.what(), "boom");
    }
  }
  EXPECT_TRUE(thrown);
  stage.StopThread();
  EXPECT_NE(stage.error(), nullptr);
}

TEST(PointStage, WithoutAnExtensionEventsPassThrough) {
  PointStage stage(nullptr);
  stage.StartThread([](std::vector<OdometryEvent>) {}, true, "normal");  // stays inline
  std::vector<OdometryEvent> events;
  KeyframeEvent event;
  event.points.resize(2);
  stage.Submit(PointEventCommand{event, {View(0)}, false}, &events);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(std::get<KeyframeEvent>(events[0]).points.size(), 2u);
}

}  // namespace
}  // namespace mgso::odometry
