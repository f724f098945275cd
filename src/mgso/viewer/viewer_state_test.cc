#include "mgso/viewer/viewer_state.h"

#include <cmath>

#include <gtest/gtest.h>

namespace mgso::viewer {
namespace {

PinholeCamera Camera() { return {32, 24, 30.0, 30.0, 15.5, 11.5}; }

system::LiveMap MapOf(int segment, int n, std::uint32_t first_id) {
  system::LiveMap live;
  live.segment = segment;
  live.map = splat::Gaussians::Zeros(n, 0);
  for (int i = 0; i < n; ++i) {
    live.map.position[3 * i] = 0.05f * static_cast<float>(i);
    live.map.position[3 * i + 2] = 1.0f;
    for (int k = 0; k < 3; ++k) live.map.log_scale[3 * i + k] = std::log(0.1f);
    live.map.rotation[4 * i] = 1.0f;
    live.map.opacity_logit[i] = 4.0f;
    live.ids.push_back(first_id + static_cast<std::uint32_t>(i));
  }
  return live;
}

system::LiveFrame FrameAt(int id, int segment) {
  system::LiveFrame frame;
  frame.frame_id = id;
  frame.timestamp = 0.1 * id;
  frame.segment = segment;
  frame.world_from_cam = SE3d(SO3d(), Vec3d(0.01 * id, 0, 0));
  frame.rgb = std::make_shared<const ImageRgb8>(32, 24, 90);
  return frame;
}

// A live run as the page sees it: poses, the map, the newest frame and its render, rates
// over the last seconds, a new segment's map replacing the old one, and the end.
TEST(ViewerState, GrowsFromALiveRunsMessages) {
  ViewerState state("", "live run", Camera());
  EXPECT_EQ(state.Info()["mode"], "live");
  EXPECT_FALSE(state.LiveFrameImage(".png"));
  EXPECT_FALSE(state.LiveRender(".png"));
  for (int id = 0; id < 5; ++id) state.Apply(FrameAt(id, 0));
  state.Apply(MapOf(0, 10, 100));
  EXPECT_EQ(state.Trajectory(3)["estimate"].size(), 2u);
  EXPECT_EQ(state.Trajectory(0)["total"], 5);
  EXPECT_TRUE(state.LiveFrameImage(".jpg"));
  const auto render = state.LiveRender(".png");
  ASSERT_TRUE(render);
  EXPECT_TRUE(state.FrameRender(2, ".png"));

  for (int k = 0; k <= 8; ++k) {
    system::LiveStats stats;
    stats.elapsed_s = 0.5 * k;
    stats.tracked = 10 * k;    // 20 frames/s
    stats.iterations = 3 * k;  // 6 iterations/s
    state.Apply(stats);
  }
  std::uint64_t sequence = 0;
  const nlohmann::json stats = state.WaitForStats(0, std::chrono::milliseconds(0), &sequence);
  EXPECT_NEAR(stats["fps"].get<double>(), 20.0, 1e-9);
  EXPECT_NEAR(stats["iterations_per_s"].get<double>(), 6.0, 1e-9);
  EXPECT_EQ(stats["gaussians"], 10);
  EXPECT_EQ(stats["poses"], 5);
  EXPECT_EQ(stats["frame_id"], 4);
  EXPECT_FALSE(stats["done"].get<bool>());

  // The run's totals at the end: counts, the rates of the stream's end kept.
  system::LiveStats totals;
  totals.totals = true;
  totals.tracked = 95;
  totals.frames_read = 100;
  state.Apply(totals);
  const nlohmann::json end = state.WaitForStats(0, std::chrono::milliseconds(0), &sequence);
  EXPECT_EQ(end["tracked"], 95);
  EXPECT_EQ(end["frames"], 100);
  EXPECT_NEAR(end["fps"].get<double>(), 20.0, 1e-9);

  const std::uint32_t version = stats["map_version"];
  state.Apply(MapOf(1, 4, 500));  // tracking lost: a new segment's map
  const MapDelta delta = ParseMapDelta(state.MapDelta(version));
  EXPECT_TRUE(delta.reset);
  EXPECT_EQ(delta.changed.size(), 4u);
  EXPECT_FALSE(state.FrameRender(2, ".png"));  // its segment is not the map's any more
  state.Apply(FrameAt(5, 1));
  EXPECT_TRUE(state.FrameRender(5, ".png"));

  state.MarkDone();
  const nlohmann::json last =
      state.WaitForStats(sequence, std::chrono::milliseconds(1000), &sequence);
  EXPECT_TRUE(last["done"].get<bool>());
}

// The ingest thread takes what the run offered, and what is still queued at the end.
TEST(ViewerState, LiveIngestTakesEveryQueuedMessage) {
  ViewerState state("", "live run", Camera());
  system::LiveChannel channel(16);
  {
    LiveIngest ingest(state, channel);
    for (int id = 0; id < 10; ++id) channel.queue.Push(FrameAt(id, 0));
  }  // Stop(): drains, then marks done
  EXPECT_EQ(state.Trajectory(0)["total"], 10);
  std::uint64_t sequence = 0;
  EXPECT_TRUE(state.WaitForStats(0, std::chrono::milliseconds(0), &sequence)["done"].get<bool>());
}

}  // namespace
}  // namespace mgso::viewer
