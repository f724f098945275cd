// Odometry front end at 640×480 on rendered synthetic frames: pixel selection, pyramid
// construction, one coarse-tracking call with 2000 points, and the initializer's work per
// frame (it runs in the tracking thread at frame rate until a segment starts).

#include <benchmark/benchmark.h>

#include "mgso/image/convert.h"
#include "mgso/odometry/front_end/coarse_tracker.h"
#include "mgso/odometry/front_end/frame.h"
#include "mgso/odometry/front_end/initializer.h"
#include "mgso/odometry/front_end/pixel_selector.h"
#include "mgso/synth/sequence.h"

namespace mgso::odometry {
namespace {

struct Fixture {
  PinholeCamera camera;
  ImageF gray0;                              // frame 0 intensities
  std::shared_ptr<PreparedFrame> reference;  // frame 0
  ImageF depth0;
  PreparedFrame next;                // frame 1 (one 30 fps step later)
  std::vector<PreparedFrame> later;  // frames 2, 4, 8: what the initializer sees
};

// The room scene's first two frames, rendered once for all benchmarks (about two seconds).
const Fixture& Room() {
  static const Fixture fixture = [] {
    synth::SynthOptions options;
    options.frames = 300;
    options.width = 640;
    options.height = 480;
    const synth::SequenceGenerator generator(options);
    Fixture f;
    f.camera = generator.camera();
    const synth::SynthFrame frame0 = generator.RenderFrame(0);
    f.gray0 = RgbToGray(frame0.rgb);
    f.depth0 = frame0.depth;
    f.reference = std::make_shared<PreparedFrame>();
    f.reference->pyramid = BuildFramePyramid(f.gray0, f.camera);
    f.next.pyramid = BuildFramePyramid(RgbToGray(generator.RenderFrame(1).rgb), f.camera);
    for (int k : {2, 4, 8}) {
      PreparedFrame later;
      later.pyramid = BuildFramePyramid(RgbToGray(generator.RenderFrame(k).rgb), f.camera);
      f.later.push_back(std::move(later));
    }
    return f;
  }();
  return fixture;
}

const FramePyramid& RoomFrame() { return Room().reference->pyramid; }

// DSO's makeImages: mean pyramid, gradients and squared gradients on all 4 levels.
void BM_FramePyramid(benchmark::State& state) {
  const Fixture& room = Room();
  for (auto _ : state) benchmark::DoNotOptimize(BuildFramePyramid(room.gray0, room.camera));
}
BENCHMARK(BM_FramePyramid)->Unit(benchmark::kMicrosecond);

// DSO's selection on the reference keyframe, at the rendered (true) depth.
std::vector<ReferencePoint> SelectedPointsWithTrueDepth(const Fixture& room, int target) {
  PixelSelector selector;
  std::vector<ReferencePoint> points;
  for (const SelectedPixel& p : selector.Select(room.reference->pyramid, target)) {
    const float z = room.depth0(p.x, p.y);
    if (z > 0) points.push_back({static_cast<float>(p.x), static_cast<float>(p.y), 1.0f / z, 1.0f});
  }
  return points;
}

// One trackNewestCoarse call (all levels, from "no motion") against a keyframe with 2000
// selected points at their true depth; the reference's depth map is built outside the loop.
void BM_CoarseTrack(benchmark::State& state) {
  const Fixture& room = Room();
  const std::vector<ReferencePoint> points = SelectedPointsWithTrueDepth(room, 2000);
  CoarseTracker tracker(CoarseTrackerOptions{}, PhotometricMode::kFree);
  tracker.SetReference(room.reference, {}, points);
  CoarseTrackAttempt attempt;
  for (auto _ : state) {
    attempt = tracker.Track(room.next, SE3d(), {}, UnknownLevelResiduals());
    // (DoNotOptimize on a double lvalue may hand it a general-purpose register and garble
    // it; pass the whole struct.)
    benchmark::DoNotOptimize(attempt);
  }
  state.counters["points"] = static_cast<double>(points.size());
  state.counters["level0_terms"] = attempt.num_points;
  state.counters["rmse"] = attempt.rmse[0];
  state.counters["good"] = attempt.good ? 1 : 0;
  state.counters["inliers"] = attempt.inlier_fraction;
}
BENCHMARK(BM_CoarseTrack)->Unit(benchmark::kMicrosecond);

// Setting a new tracking reference (splat, pyramid, dilation) from 2000 points.
void BM_SetTrackingReference(benchmark::State& state) {
  const Fixture& room = Room();
  const std::vector<ReferencePoint> points = SelectedPointsWithTrueDepth(room, 2000);
  CoarseTracker tracker(CoarseTrackerOptions{}, PhotometricMode::kFree);
  for (auto _ : state) tracker.SetReference(room.reference, {}, points);
}
BENCHMARK(BM_SetTrackingReference)->Unit(benchmark::kMicrosecond);

// The initializer's TrackFrame on one frame after the first (before the snap every frame
// starts from t = 0, ρ = 1, so this is the per-frame cost while it waits for a baseline).
// Arg: 0 → frame 1, 1..3 → frames 2, 4, 8.
void BM_InitializerTrackFrame(benchmark::State& state) {
  const Fixture& room = Room();
  const int which = static_cast<int>(state.range(0));
  const PreparedFrame& frame = which == 0 ? room.next : room.later[which - 1];
  Initializer initializer;
  InitializerStatus status = InitializerStatus::kTracking;
  for (auto _ : state) {
    state.PauseTiming();
    initializer.SetFirst(room.reference);
    state.ResumeTiming();
    status = initializer.TrackFrame(frame);
  }
  const InitializerFrameStats& stats = initializer.last_frame_stats();
  for (int l = 0; l < initializer.num_levels(); ++l) {
    state.counters["points_l" + std::to_string(l)] = initializer.num_points(l);
    state.counters["lin_l" + std::to_string(l)] = stats.linearizations[l];
  }
  state.counters["rmse_l0"] = stats.rmse.empty() ? 0.0 : stats.rmse[0];
  state.counters["snapped"] = status == InitializerStatus::kSnapped ? 1 : 0;
}
BENCHMARK(BM_InitializerTrackFrame)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

// The initializer's first frame: selection on every level and the neighbour search.
void BM_InitializerSetFirst(benchmark::State& state) {
  const Fixture& room = Room();
  Initializer initializer;
  for (auto _ : state) initializer.SetFirst(room.reference);
}
BENCHMARK(BM_InitializerSetFirst)->Unit(benchmark::kMillisecond);

// A selector reused across frames, as in a run: after the first call the potential has
// adapted to the target and most calls run the selection once.
void BM_PixelSelection(benchmark::State& state) {
  const FramePyramid& frame = RoomFrame();
  const int target = static_cast<int>(state.range(0));
  PixelSelector selector;
  std::size_t selected = 0;
  for (auto _ : state) {
    const auto pixels = selector.Select(frame, target);
    selected = pixels.size();
    benchmark::DoNotOptimize(pixels.data());
  }
  state.counters["selected"] = static_cast<double>(selected);
  state.counters["potential"] = selector.last_potential();
  state.counters["candidates"] = selector.last_candidates();
}
BENCHMARK(BM_PixelSelection)->Arg(2000)->Arg(500)->Arg(8000)->Unit(benchmark::kMicrosecond);

// The histogram pass alone (DSO's makeHists).
void BM_PixelSelectionThresholds(benchmark::State& state) {
  const FramePyramid& frame = RoomFrame();
  const PixelSelector selector;
  for (auto _ : state) benchmark::DoNotOptimize(selector.BlockThresholds(frame));
}
BENCHMARK(BM_PixelSelectionThresholds)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mgso::odometry

BENCHMARK_MAIN();
