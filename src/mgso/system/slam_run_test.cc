#include "mgso/system/slam_run.h"

#include <map>
#include <optional>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mgso/synth/synthetic_dataset.h"
#include "mgso/system/odometry_run.h"
#include "mgso/testing/expect_error.h"

namespace mgso::system {
namespace {

TEST(SummarizeLatencies, NearestRankPercentiles) {
  std::vector<double> latencies;
  for (int i = 100; i >= 1; --i) latencies.push_back(i);  // 1..100 ms, unsorted
  const LatencySummary s = SummarizeLatencies(latencies);
  EXPECT_EQ(s.frames, 100);
  EXPECT_DOUBLE_EQ(s.p50_ms, 50.0);
  EXPECT_DOUBLE_EQ(s.p95_ms, 95.0);
  EXPECT_DOUBLE_EQ(s.max_ms, 100.0);
  EXPECT_DOUBLE_EQ(s.mean_ms, 50.5);
}

TEST(SummarizeLatencies, FewAndNoFrames) {
  const LatencySummary one = SummarizeLatencies({7.0});
  EXPECT_DOUBLE_EQ(one.p50_ms, 7.0);
  EXPECT_DOUBLE_EQ(one.p95_ms, 7.0);
  // 20 frames: the 95th percentile is the 19th smallest, so one slow frame does not count.
  std::vector<double> twenty(19, 10.0);
  twenty.push_back(500.0);
  EXPECT_DOUBLE_EQ(SummarizeLatencies(twenty).p95_ms, 10.0);
  twenty.push_back(500.0);  // 21 frames: the 20th smallest is a slow one
  EXPECT_DOUBLE_EQ(SummarizeLatencies(twenty).p95_ms, 500.0);
  const LatencySummary none = SummarizeLatencies({});
  EXPECT_EQ(none.frames, 0);
  EXPECT_DOUBLE_EQ(none.p95_ms, 0.0);
}

TEST(RunSettings, RejectsUnknownMapperPriorityAndBadThreads) {
  RunSettings settings;
  settings.mapper_priority = "realtime";
  testing::ExpectInputError([&] { settings.Validate(); }, {"run.mapper_priority"});
  settings = RunSettings{};
  settings.final_threads = -1;
  testing::ExpectInputError([&] { settings.Validate(); }, {"run.final_threads"});
  for (const int threads : {-1, 257}) {
    settings = RunSettings{};
    settings.mapper_threads = threads;
    testing::ExpectInputError([&] { settings.Validate(); }, {"run.mapper_threads"});
  }
  settings = RunSettings{};
  settings.shedding.points_backlog = 1;
  testing::ExpectInputError([&] { settings.Validate(); }, {"run.shedding.points_backlog"});
}

// A synthetic sequence rendered once and served from memory, so that real-time playback is
// paced by the clock alone (rendering a frame takes longer than its period).
class MemoryDataset : public io::Dataset {
 public:
  explicit MemoryDataset(const synth::SynthOptions& options)
      : source_(options, synth::RenderCacheFromEnvironment()) {
    for (int i = 0; i < *source_.size(); ++i) frames_.push_back(source_.ReadFrame(i));
  }
  const io::SequenceInfo& info() const override { return source_.info(); }
  std::optional<int> size() const override { return static_cast<int>(frames_.size()); }
  io::Frame ReadFrame(int index) override { return frames_.at(static_cast<std::size_t>(index)); }
  const std::vector<io::TimedPose>& ground_truth() const override { return source_.ground_truth(); }

 private:
  synth::SyntheticDataset source_;
  std::vector<io::Frame> frames_;
};

// The room at 320×240, rendered with two threads.
synth::SynthOptions SmallSequence(int frames) {
  synth::SynthOptions synth;
  synth.frames = frames;
  synth.width = 320;
  synth.height = 240;
  synth.threads = 2;
  return synth;
}

// The real-time path on a stream ten times faster than its timestamps (frames every
// 3.3 ms at 320×240): the back end falls behind and catches up by DSO's rule, the tracker
// keeps tracking every frame it gets, and the trajectory stays consistent and accurate.
// (At three times, 11 ms, a 2-core EPYC's back end kept up and nothing was caught up.)
TEST(RunSlam, ThreadedRealTimeCatchesUpAndKeepsTheTrajectoryConsistent) {
  MemoryDataset dataset(SmallSequence(90));
  SlamConfig config;
  config.run.final_iterations = 0;
  SlamRunOptions options;
  options.realtime = true;
  options.fps = 300.0;
  const SlamRunResult result = RunSlam(dataset, config, options, nullptr);

  EXPECT_EQ(result.frames_read, 90);
  // How many frames reach the tracker and stay tracked depends on the machine and its load
  // (measured at three times the rate on a 2-core Xeon at 2.0 GHz: quiet, 81-90 handed over,
  // one or two segments; with two other busy processes, 46-47 handed over, 25-30 tracked,
  // two or three segments: threaded at 320×240 the track is sometimes lost, a known
  // weakness, see the ATE note below). So this checks that a good part of what the tracker
  // got was tracked.
  EXPECT_GT(result.frames_tracked_in, 0);
  EXPECT_GE(result.odometry_stats.tracked_frames, 0.4 * result.frames_tracked_in);
  // The back end could not make every keyframe in time: it made the newest frames
  // keyframes or skipped traces instead.
  EXPECT_GT(result.back_end.demoted_keyframes + result.back_end.skipped_traces, 0);
  EXPECT_GT(result.back_end.cpu_s, 0.0);
  EXPECT_GE(result.keyframes.size(), 4u);

  // Every keyframe is a tracked frame at the same pose (promoted frames included), and no
  // other frame claims to be one.
  std::map<int, const odometry::TrajectoryEntry*> by_timestamp_ms;
  for (const odometry::TrajectoryEntry& e : result.trajectory) {
    by_timestamp_ms[static_cast<int>(std::lround(e.timestamp * 1e3))] = &e;
  }
  int keyframes_in_trajectory = 0;
  for (const odometry::TrajectoryEntry& e : result.trajectory)
    keyframes_in_trajectory += e.is_keyframe;
  EXPECT_EQ(keyframes_in_trajectory, static_cast<int>(result.keyframes.size()));
  for (const odometry::TrajectoryEntry& k : result.keyframes) {
    const auto it = by_timestamp_ms.find(static_cast<int>(std::lround(k.timestamp * 1e3)));
    ASSERT_NE(it, by_timestamp_ms.end()) << "keyframe at " << k.timestamp << " s not tracked";
    EXPECT_TRUE(it->second->is_keyframe);
    EXPECT_LT((it->second->world_from_cam.translation() - k.world_from_cam.translation()).norm(),
              1e-9);
  }

  // At 320×240 the threaded window is far less accurate than the inline one (measured on
  // this sequence: 0.5 % deterministic, 3–9 % threaded at 1–3× speed, up to 16 % with two
  // other busy processes; at 640×480 both are 0.03–0.04 %), so the bound only catches
  // broken poses (a mis-placed promoted keyframe or placeholder gives tens of percent).
  nlohmann::json metrics;
  AddTrajectoryMetrics(result.trajectory, dataset.ground_truth(), 0.01, &metrics);
  ASSERT_TRUE(metrics.contains("ate_percent_of_path"));
  EXPECT_LT(metrics["ate_percent_of_path"].get<double>(), 25.0);

  // Accounting: a latency per frame handed to the tracker, a shedding level per frame it
  // tracked (the initializer's passed-over frames have neither).
  EXPECT_EQ(result.latency.frames, result.frames_tracked_in);
  EXPECT_LE(result.latency.p50_ms, result.latency.p95_ms);
  EXPECT_LE(result.latency.p95_ms, result.latency.max_ms);
  int shed_frames = 0;
  for (int n : result.shedding.frames_at_level) shed_frames += n;
  EXPECT_EQ(shed_frames, result.frames_tracked_in);
  EXPECT_EQ(result.frames_tracked_in + result.dropped_frames + result.initializer_skipped_frames,
            result.frames_read);
  EXPECT_GT(result.cpu.tracking_s, 0.0);
  EXPECT_GT(result.cpu.reader_s, 0.0);
  // A new segment's next frame waits for the back end's first reference unless it has
  // already arrived: once per segment at most, never for later frames.
  EXPECT_LE(result.back_end.first_reference_waits, result.odometry_stats.segments);

  // Playback (run.preload, run.hold_clock_while_initializing): every frame decoded before
  // the clock started, and the first segment's initialization on a held clock: its frames
  // were released on demand, the first of them before any paced one.
  EXPECT_EQ(result.preloaded_frames, 90);
  ASSERT_EQ(static_cast<int>(result.frame_latencies.size()), result.frames_tracked_in);
  EXPECT_TRUE(result.frame_latencies.front().on_demand);
  EXPECT_GT(result.clock_held_s, 0.0);
  for (std::size_t i = 1; i < result.frame_latencies.size(); ++i) {
    EXPECT_GT(result.frame_latencies[i].frame_id, result.frame_latencies[i - 1].frame_id);
  }
}

// The live observer's channel (mgso run --view): every tracked frame's pose and image, the
// stats and the map with one id per Gaussian arrive in order; a channel nobody empties
// only drops messages, it never holds the run up.
TEST(RunSlam, OffersALiveObserverFramesStatsAndMapsWithoutWaiting) {
  MemoryDataset dataset(SmallSequence(40));
  SlamConfig config;
  config.run.final_iterations = 0;
  SlamRunOptions options;
  options.deterministic = true;
  LiveChannel channel(4096);
  channel.map_period_s = 0.0;
  channel.stats_period_s = 0.0;
  options.live = &channel;
  const SlamRunResult result = RunSlam(dataset, config, options, nullptr);
  EXPECT_EQ(channel.dropped.load(), 0);

  std::vector<LiveFrame> frames;
  std::vector<LiveStats> stats;
  std::optional<LiveMap> last_map;
  while (std::optional<LiveUpdate> update = channel.queue.TryPop()) {
    if (auto* f = std::get_if<LiveFrame>(&*update)) frames.push_back(std::move(*f));
    if (auto* s = std::get_if<LiveStats>(&*update)) stats.push_back(*s);
    if (auto* m = std::get_if<LiveMap>(&*update)) last_map = std::move(*m);
  }
  // Every tracked frame once, in order, with its image; the poses are the tracking-time
  // ones of the trajectory's frames (refined later only where keyframes moved). A segment's
  // first frame has no tracking of its own: the initializer gives it its pose.
  std::map<int, const odometry::TrajectoryEntry*> by_frame;
  for (const odometry::TrajectoryEntry& e : result.trajectory) by_frame[e.frame_id] = &e;
  EXPECT_EQ(frames.size() + static_cast<std::size_t>(result.odometry_stats.segments),
            result.trajectory.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(frames[i].frame_id, frames[i - 1].frame_id);
    }
    const auto found = by_frame.find(frames[i].frame_id);
    ASSERT_NE(found, by_frame.end())
        << "frame " << frames[i].frame_id << " is not in the trajectory";
    EXPECT_EQ(frames[i].segment, found->second->segment);
    ASSERT_NE(frames[i].rgb, nullptr);
    EXPECT_EQ(frames[i].rgb->width(), result.camera.width);
    EXPECT_LT((frames[i].world_from_cam.translation() - found->second->world_from_cam.translation())
                  .norm(),
              0.05);
  }
  ASSERT_FALSE(stats.empty());
  for (std::size_t i = 1; i < stats.size(); ++i) EXPECT_GE(stats[i].tracked, stats[i - 1].tracked);
  EXPECT_EQ(stats.back().tracked, result.frames_tracked_in);
  ASSERT_TRUE(last_map.has_value());
  EXPECT_EQ(last_map->segment, result.map_segment);
  ASSERT_EQ(static_cast<int>(last_map->ids.size()), last_map->map.size());
  EXPECT_EQ(std::set<std::uint32_t>(last_map->ids.begin(), last_map->ids.end()).size(),
            last_map->ids.size());
  // The last keyframes seed after the last frame's offer: the result has the final map and
  // its ids (what mgso run --view sends at the end).
  EXPECT_GE(result.map.size(), last_map->map.size());
  EXPECT_EQ(static_cast<int>(result.map_ids.size()), result.map.size());

  // Nobody empties a one-message channel: the run is the same, the messages are dropped.
  LiveChannel full(1);
  full.map_period_s = 0.0;
  full.stats_period_s = 0.0;
  options.live = &full;
  const SlamRunResult unobserved = RunSlam(dataset, config, options, nullptr);
  EXPECT_GT(full.dropped.load(), 0);
  EXPECT_EQ(unobserved.trajectory.size(), result.trajectory.size());
  EXPECT_EQ(unobserved.map.position, result.map.position);  // deterministic: bit for bit
}

}  // namespace
}  // namespace mgso::system
