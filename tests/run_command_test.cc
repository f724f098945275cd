// `mgso run` end to end on a short synthetic sequence: every output is written and parses
// (trajectory covering the frames, keyframes, a loadable 3DGS map, points with their sources,
// metrics present and sane, config, renders), in the threaded and the deterministic mode;
// deterministic runs repeat bit for bit; Ctrl-C (SIGINT) still writes every output; an
// unreadable frame is skipped and counted; bad input is an error.

#include "tests/run_command.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mgso/eval/render_evaluation.h"
#include "mgso/io/config.h"
#include "mgso/io/point_cloud_ply.h"
#include "mgso/io/trajectory.h"
#include "mgso/splat/splat_ply.h"
#include "mgso/testing/temp_dir.h"

namespace mgso::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 45;

class RunCommandTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScopedTempDir();
    // One synth thread: under ThreadSanitizer (the TSan build runs this test) oneTBB's
    // uninstrumented joins would look like races; `mgso run` itself uses no TBB pool.
    const auto result =
        RunMgso({"synth", (dir_->path() / "seq").string(), "--frames", std::to_string(kFrames),
                 "--width", "320", "--height", "240", "--threads", "1"});
    ASSERT_EQ(result.exit_code, 0) << result.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path Sequence() { return dir_->path() / "seq"; }
  static ScopedTempDir* dir_;
};
ScopedTempDir* RunCommandTest::dir_ = nullptr;

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream file(path);
  return nlohmann::json::parse(file);
}

// How well a run must track. Offline every frame after the initializer's is tracked at a
// fraction of a percent; in real time the threaded back end catches up by DSO's rule and
// its accuracy depends on the CPU time it gets (the suite runs two tests at once; the
// measurements are scripts/realtime_bench.sh's), so there only broken runs fail.
struct TrackingBounds {
  int untracked_frames = 12;  // at most (the initializer's)
  double max_ate_percent = 1.0;
  // Extra points need the back end's tracing, which real-time load shedding may skip for a
  // whole short run when the suite runs another test beside it.
  bool extra_points = true;
};
constexpr TrackingBounds kRealTimeBounds{kFrames / 2, 10.0, false};

// Every output of a finished run over `frames` input frames.
void ExpectCompleteOutputs(const fs::path& out, int frames, TrackingBounds bounds = {}) {
  const auto trajectory = io::ReadTumTrajectory(out / "trajectory.txt");
  const auto keyframes = io::ReadTumTrajectory(out / "keyframes.txt");
  EXPECT_GT(static_cast<int>(trajectory.size()), frames - bounds.untracked_frames);
  EXPECT_LE(static_cast<int>(trajectory.size()), frames);
  EXPECT_GE(keyframes.size(), 3u);
  EXPECT_GE(trajectory.front().timestamp, 1.0);  // input timestamps (synth starts at 1 s)

  // One exposure per tracked frame of the map's segment, the first (its first keyframe's)
  // the identity: the map holds that keyframe's colours.
  const std::vector<eval::FrameExposure> exposures = eval::ReadExposures(out / "exposure.txt");
  ASSERT_FALSE(exposures.empty());
  EXPECT_LE(exposures.size(), trajectory.size());
  EXPECT_EQ(exposures.front().exposure.gain, 1.0f);
  for (const eval::FrameExposure& e : exposures) EXPECT_GT(e.exposure.gain, 0.0f);

  const splat::Gaussians map = splat::ReadSplatPly(out / "map.ply");
  EXPECT_GT(map.size(), 1000);
  for (float x : map.position) ASSERT_TRUE(std::isfinite(x));

  const auto points = io::ReadPointCloudPly(out / "points.ply");
  int sources[4] = {};
  for (const auto& p : points) {
    ASSERT_LT(p.source, 4);
    ++sources[p.source];
  }
  EXPECT_GT(sources[0] + sources[1], 100);
  if (bounds.extra_points) {
    EXPECT_GT(sources[2], 0);  // extra
  }
  EXPECT_GT(sources[3], 0);  // interpolated

  const nlohmann::json m = ReadJson(out / "metrics.json");
  EXPECT_EQ(m["frames"], frames);
  EXPECT_EQ(m["keyframes"].get<int>(), static_cast<int>(keyframes.size()));
  EXPECT_EQ(m["num_gaussians"].get<int>(), map.size());
  EXPECT_EQ(m["map_bytes"].get<std::uintmax_t>(), fs::file_size(out / "map.ply"));
  EXPECT_GT(m["mapping_iterations"].get<int>(), 0);
  // Each iteration trains one keyframe: the uses of all keyframes add up to the iterations,
  // those by the end of the stream to the iterations before the final ones.
  const nlohmann::json& uses = m["mapping"]["keyframe_uses"];
  ASSERT_TRUE(uses.is_array());
  EXPECT_GE(uses.size(), keyframes.size() / 2);
  int total_uses = 0, stream_uses = 0;
  for (const nlohmann::json& k : uses) {
    EXPECT_LE(k["stream_uses"].get<int>(), k["uses"].get<int>());
    EXPECT_GE(k["timestamp"].get<double>(), 1.0);
    total_uses += k["uses"].get<int>();
    stream_uses += k["stream_uses"].get<int>();
  }
  EXPECT_EQ(total_uses, m["mapping_iterations"].get<int>());
  EXPECT_EQ(stream_uses, m["mapping_iterations"].get<int>() - m["final_iterations"].get<int>());
  EXPECT_GT(m["tracking_fps"].get<double>(), 0.0);
  EXPECT_GT(m["wall_s"].get<double>(), 0.0);
  EXPECT_GT(m["peak_rss_mb"].get<double>(), 10.0);
  // The map's camera (what mgso view renders with): the synthetic 320×240 pinhole.
  ASSERT_TRUE(m.contains("camera"));
  EXPECT_EQ(m["camera"]["width"], 320);
  EXPECT_EQ(m["camera"]["height"], 240);
  EXPECT_GT(m["camera"]["fx"].get<double>(), 100.0);
  EXPECT_NEAR(m["camera"]["cx"].get<double>(), 159.5, 5.0);
  EXPECT_NEAR(m["camera"]["cy"].get<double>(), 119.5, 5.0);
  ASSERT_TRUE(m.contains("ate_rmse_m"));
  EXPECT_LT(m["ate_percent_of_path"].get<double>(), bounds.max_ate_percent);
  ASSERT_TRUE(m["psnr_db"].is_number());
  EXPECT_GT(m["psnr_db"].get<double>(), 18.0);
  EXPECT_GT(m["ssim"].get<double>(), 0.5);
  EXPECT_LE(m["ssim"].get<double>(), 1.0);

  EXPECT_TRUE(fs::exists(out / "config.yaml"));
  int renders = 0;
  for (const auto& entry : fs::directory_iterator(out / "renders")) {
    renders += entry.path().extension() == ".png" ? 1 : 0;
  }
  EXPECT_GT(renders, 0);
}

TEST_F(RunCommandTest, ThreadedRunWritesEveryOutput) {
  const fs::path out = dir_->path() / "threaded";
  const auto result =
      RunMgso({"run", Sequence().string(), "--output", out.string(), "--final-iterations", "100"});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("PSNR"), std::string::npos) << result.output;
  ExpectCompleteOutputs(out, kFrames);
  const nlohmann::json m = ReadJson(out / "metrics.json");
  EXPECT_EQ(m["dropped_frames"], 0);  // not real time: every frame is tracked
  EXPECT_EQ(m["final_iterations"], 100);
}

TEST_F(RunCommandTest, RealTimeRunWritesEveryOutput) {
  const fs::path out = dir_->path() / "realtime";
  const auto result = RunMgso({"run", Sequence().string(), "--output", out.string(), "--realtime",
                               "--final-iterations", "50"});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  ExpectCompleteOutputs(out, kFrames, kRealTimeBounds);
  const nlohmann::json m = ReadJson(out / "metrics.json");
  EXPECT_TRUE(m["realtime"].get<bool>());
  // The real-time path's accounting: the back end ran in its own thread, every frame read
  // was tracked, dropped or passed over, and each tracked one has a latency and a level.
  EXPECT_GT(m["thread_cpu_s"]["back_end"].get<double>(), 0.0);
  EXPECT_GT(m["thread_cpu_s"]["tracking"].get<double>(), 0.0);
  EXPECT_GT(m["thread_cpu_s"]["reader"].get<double>(), 0.0);
  const nlohmann::json& latency = m["tracking_latency_ms"];
  EXPECT_EQ(latency["frames"].get<int>() + m["dropped_frames"].get<int>() +
                m["initializer_skipped_frames"].get<int>(),
            kFrames);
  EXPECT_LE(latency["p50"].get<double>(), latency["p95"].get<double>());
  EXPECT_LE(latency["p95"].get<double>(), latency["max"].get<double>());
  int at_levels = 0;
  for (const auto& n : m["load_shedding"]["frames_at_level"]) at_levels += n.get<int>();
  EXPECT_EQ(at_levels, latency["frames"].get<int>());
  EXPECT_GE(m["load_shedding"]["mapper_yielded_to_densification_s"].get<double>(), 0.0);
  // The stream lasts as long as the sequence (44 frame intervals at 30 fps).
  EXPECT_GT(m["stream_s"].get<double>(), 44.0 / 30.0 - 0.05);
}

TEST_F(RunCommandTest, DeterministicRunsRepeatBitForBit) {
  const fs::path a = dir_->path() / "det_a";
  const fs::path b = dir_->path() / "det_b";
  for (const fs::path& out : {a, b}) {
    const auto result = RunMgso({"run", Sequence().string(), "--output", out.string(),
                                 "--deterministic", "--final-iterations", "50"});
    ASSERT_EQ(result.exit_code, 0) << result.output;
  }
  ExpectCompleteOutputs(a, kFrames);
  EXPECT_EQ(io::ReadTextFile(a / "trajectory.txt"), io::ReadTextFile(b / "trajectory.txt"));
  EXPECT_EQ(io::ReadTextFile(a / "map.ply"), io::ReadTextFile(b / "map.ply"));
  EXPECT_EQ(io::ReadTextFile(a / "points.ply"), io::ReadTextFile(b / "points.ply"));
  // The saved config reproduces the run.
  const fs::path c = dir_->path() / "det_c";
  const auto rerun = RunMgso({"run", Sequence().string(), "--output", c.string(), "--config",
                              (a / "config.yaml").string(), "--deterministic"});
  ASSERT_EQ(rerun.exit_code, 0) << rerun.output;
  EXPECT_EQ(io::ReadTextFile(a / "map.ply"), io::ReadTextFile(c / "map.ply"));
}

TEST_F(RunCommandTest, InterruptStillWritesEveryOutput) {
  // A longer sequence in real time, interrupted after 3 s by SIGINT (as Ctrl-C).
  const fs::path seq = dir_->path() / "long";
  ASSERT_EQ(RunMgso({"synth", seq.string(), "--frames", "240", "--width", "320", "--height", "240",
                     "--threads", "1"})
                .exit_code,
            0);
  const fs::path out = dir_->path() / "interrupted";
  const auto result =
      RunCommand("timeout", {"--preserve-status", "-s", "INT", "3", MGSO_BINARY, "run",
                             seq.string(), "--output", out.string(), "--realtime"});
  ASSERT_EQ(result.exit_code, 130) << result.output;  // 128 + SIGINT
  const nlohmann::json m = ReadJson(out / "metrics.json");
  EXPECT_TRUE(m["interrupted"].get<bool>());
  // Some frames were processed, not all (the count depends on the machine: a sanitizer
  // build reads few in 3 s), and what was tracked of them is in the trajectory.
  const int frames = m["frames_processed"].get<int>();
  EXPECT_GT(frames, 0);
  EXPECT_LT(frames, 240);
  EXPECT_LE(static_cast<int>(io::ReadTumTrajectory(out / "trajectory.txt").size()), frames);
  EXPECT_NO_THROW(splat::ReadSplatPly(out / "map.ply"));
  EXPECT_NO_THROW(io::ReadPointCloudPly(out / "points.ply"));
  EXPECT_TRUE(fs::exists(out / "config.yaml"));
}

TEST_F(RunCommandTest, UnreadableFrameIsSkippedAndCounted) {
  const fs::path seq = dir_->path() / "damaged";
  fs::copy(Sequence(), seq, fs::copy_options::recursive);
  std::vector<fs::path> images;
  for (const auto& entry : fs::directory_iterator(seq / "rgb")) images.push_back(entry.path());
  std::sort(images.begin(), images.end());
  ASSERT_EQ(static_cast<int>(images.size()), kFrames);
  std::ofstream(images[30], std::ios::trunc) << "not a png";
  const fs::path out = dir_->path() / "damaged_run";
  const auto result = RunMgso({"run", seq.string(), "--output", out.string(), "--deterministic",
                               "--final-iterations", "20"});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find(images[30].filename().string()), std::string::npos) << result.output;
  const nlohmann::json m = ReadJson(out / "metrics.json");
  EXPECT_EQ(m["unreadable_frames"], 1);
  EXPECT_EQ(m["frames"], kFrames - 1);
}

TEST_F(RunCommandTest, BadInputIsAnError) {
  const auto missing = RunMgso(
      {"run", (dir_->path() / "nothing").string(), "--output", (dir_->path() / "x").string()});
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_NE(missing.output.find("nothing"), std::string::npos) << missing.output;
  const auto bad_option = RunMgso({"run", Sequence().string(), "--set", "run.final_iterations=-3"});
  EXPECT_EQ(bad_option.exit_code, 1) << bad_option.output;
  EXPECT_NE(bad_option.output.find("run.final_iterations"), std::string::npos) << bad_option.output;
  const auto bad_mode = RunMgso({"run", Sequence().string(), "--set", "points.mode=dense"});
  EXPECT_EQ(bad_mode.exit_code, 1) << bad_mode.output;
  EXPECT_NE(bad_mode.output.find("points.mode"), std::string::npos) << bad_mode.output;
}

}  // namespace
}  // namespace mgso::testing
