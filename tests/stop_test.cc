// Stopping mgso from outside (docs/reliability.md, "Outputs that survive any stop"): SIGTERM
// and SIGINT write every output and exit with 128 + the signal; a second signal stops at
// once; SIGKILL at any moment leaves each output whole or absent; a second run into a
// folder another run is using is refused; a reused folder keeps nothing of the earlier run.

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mgso/io/config.h"
#include "mgso/io/point_cloud_ply.h"
#include "mgso/io/trajectory.h"
#include "mgso/splat/splat_ply.h"
#include "mgso/testing/temp_dir.h"

#include "tests/run_command.h"

namespace mgso::testing {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

constexpr int kFrames = 90;

class StopTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScopedTempDir();
    const auto result = RunMgso({"synth", Sequence().string(), "--frames", std::to_string(kFrames),
                                 "--width", "160", "--height", "120", "--threads", "1"});
    ASSERT_EQ(result.exit_code, 0) << result.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path Sequence() { return dir_->path() / "seq"; }
  static fs::path Out(const std::string& name) { return dir_->path() / name; }

  // Starts `mgso args...` in the background, logging to OUT.log.
  static std::unique_ptr<BackgroundCommand> Start(const std::vector<std::string>& args,
                                                  const fs::path& log) {
    return std::make_unique<BackgroundCommand>(MGSO_BINARY, args, log.string());
  }
  // Waits until `path` exists (the command has set up its output folder) or it ended.
  static void WaitFor(const fs::path& path, BackgroundCommand& command) {
    for (int k = 0; k < 3000 && !fs::exists(path) && command.Running(); ++k) {
      std::this_thread::sleep_for(milliseconds(10));
    }
  }

  static ScopedTempDir* dir_;
};
ScopedTempDir* StopTest::dir_ = nullptr;

nlohmann::json ReadJson(const fs::path& path) {
  return nlohmann::json::parse(io::ReadTextFile(path));
}

// Every output `mgso run` writes, parsed; `whole_or_absent`: a missing one is fine (a kill),
// otherwise all must be there.
void ExpectRunOutputs(const fs::path& out, bool whole_or_absent) {
  const auto check = [&](const char* name, const auto& parse) {
    SCOPED_TRACE(name);
    if (whole_or_absent && !fs::exists(out / name)) return;
    EXPECT_NO_THROW(parse(out / name));
  };
  check("config.yaml",
        [](const fs::path& p) { io::ReadYamlLeaves(io::ReadTextFile(p), p.string()); });
  check("trajectory.txt", [](const fs::path& p) { io::ReadTumTrajectory(p); });
  check("keyframes.txt", [](const fs::path& p) { io::ReadTumTrajectory(p); });
  check("points.ply", [](const fs::path& p) { io::ReadPointCloudPly(p); });
  check("map.ply", [](const fs::path& p) { splat::ReadSplatPly(p); });
  check("metrics.json", [](const fs::path& p) {
    const nlohmann::json m = ReadJson(p);
    if (!m.contains("frames")) throw std::runtime_error("no frames in metrics.json");
  });
  // Nothing but the outputs, the lock and (after a kill) hidden temporaries.
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    const bool known =
        name == ".mgso.lock" || name == "renders" || name == "exposure.txt" ||
        name == "tracking_latency.txt" || name == "config.yaml" || name == "trajectory.txt" ||
        name == "keyframes.txt" || name == "points.ply" || name == "map.ply" ||
        name == "metrics.json" ||
        (whole_or_absent && name.rfind('.', 0) == 0 && name.find(".tmp-") != std::string::npos);
    EXPECT_TRUE(known) << name;
  }
}

TEST_F(StopTest, SigtermWritesEveryOutputAndExits143) {
  const fs::path out = Out("sigterm");
  auto run = Start(
      {"run", Sequence().string(), "-o", out.string(), "--realtime", "--final-iterations", "0"},
      Out("sigterm.log"));
  WaitFor(out / "config.yaml", *run);
  std::this_thread::sleep_for(milliseconds(1500));
  run->Signal(SIGTERM);
  ASSERT_EQ(run->Wait(), 128 + SIGTERM) << run->Output();
  EXPECT_NE(run->Output().find("SIGTERM after"), std::string::npos) << run->Output();
  ExpectRunOutputs(out, /*whole_or_absent=*/false);
  const nlohmann::json m = ReadJson(out / "metrics.json");
  EXPECT_TRUE(m["interrupted"].get<bool>());
  const int processed = m["frames_processed"].get<int>();
  EXPECT_LT(processed, kFrames);
  EXPECT_LE(static_cast<int>(io::ReadTumTrajectory(out / "trajectory.txt").size()), processed);
  EXPECT_NE(run->Output().find("frames " + std::to_string(processed) + " "), std::string::npos)
      << run->Output();
}

TEST_F(StopTest, SigkillAtAnyMomentLeavesEachOutputWholeOrAbsent) {
  // The duration of a whole run, then kills spread over it (most near its end, where the
  // outputs are written); each run reuses the folder.
  const fs::path out = Out("sigkill");
  const std::vector<std::string> args = {"run",        Sequence().string(),  "-o",
                                         out.string(), "--final-iterations", "40"};
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(RunMgso(args).exit_code, 0);
  const double whole_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  ExpectRunOutputs(out, /*whole_or_absent=*/false);
  for (const double fraction : {0.5, 0.85, 0.93, 0.97, 0.99}) {
    SCOPED_TRACE(fraction);
    auto run = Start(args, Out("sigkill.log"));
    std::this_thread::sleep_for(milliseconds(static_cast<int>(fraction * whole_ms)));
    run->Signal(SIGKILL);
    run->Wait();
    ExpectRunOutputs(out, /*whole_or_absent=*/true);
  }
  // The next run in the folder removes what the killed ones left.
  ASSERT_EQ(RunMgso(args).exit_code, 0);
  ExpectRunOutputs(out, /*whole_or_absent=*/false);
}

TEST_F(StopTest, ASecondRunIntoAFolderInUseIsRefused) {
  const fs::path out = Out("shared");
  auto first = Start(
      {"run", Sequence().string(), "-o", out.string(), "--realtime", "--final-iterations", "0"},
      Out("shared.log"));
  WaitFor(out / "config.yaml", *first);
  ASSERT_TRUE(first->Running()) << first->Output();
  const auto second = RunMgso({"odometry", Sequence().string(), "-o", out.string()});
  EXPECT_EQ(second.exit_code, 1) << second.output;
  EXPECT_NE(second.output.find("another running mgso (pid"), std::string::npos) << second.output;
  first->Signal(SIGINT);
  EXPECT_EQ(first->Wait(), 128 + SIGINT) << first->Output();
  ExpectRunOutputs(out, /*whole_or_absent=*/false);  // the first run's, untouched
}

TEST_F(StopTest, ASecondSignalStopsAtOnceAndWhatIsWrittenStaysWhole) {
  const fs::path out = Out("twice");
  auto run = Start(
      {"run", Sequence().string(), "-o", out.string(), "--realtime", "--final-iterations", "1000"},
      Out("twice.log"));
  WaitFor(out / "config.yaml", *run);
  std::this_thread::sleep_for(milliseconds(1000));
  run->Signal(SIGINT);
  std::this_thread::sleep_for(milliseconds(300));  // a repeat within 100 ms is the same request
  run->Signal(SIGINT);
  EXPECT_EQ(run->Wait(), 128 + SIGINT) << run->Output();
  ExpectRunOutputs(out, /*whole_or_absent=*/true);
}

TEST_F(StopTest, InterruptedTrainingWritesItsMapAsItIs) {
  const fs::path out = Out("train");
  auto train = Start({"train", Sequence().string(), "-o", out.string(), "--iterations", "1000000",
                      "--init", "random"},
                     Out("train.log"));
  WaitFor(out / "config.yaml", *train);
  std::this_thread::sleep_for(milliseconds(1000));
  train->Signal(SIGINT);
  ASSERT_EQ(train->Wait(), 128 + SIGINT) << train->Output();
  EXPECT_GT(splat::ReadSplatPly(out / "map.ply").size(), 0);
  const nlohmann::json m = ReadJson(out / "metrics.json");
  EXPECT_TRUE(m["interrupted"].get<bool>());
  EXPECT_LT(m["iterations"].get<int>(), 1000000);
}

TEST_F(StopTest, InterruptedOdometryWritesItsOutputs) {
  const fs::path out = Out("odometry");
  auto odometry = Start({"odometry", Sequence().string(), "-o", out.string()}, Out("odo.log"));
  WaitFor(out / "config.yaml", *odometry);
  odometry->Signal(SIGTERM);
  const int status = odometry->Wait();
  // (A run that ended before the signal came exits 0; either way every output is there.)
  EXPECT_TRUE(status == 128 + SIGTERM || status == 0) << status << odometry->Output();
  EXPECT_NO_THROW(io::ReadTumTrajectory(out / "trajectory.txt"));
  EXPECT_NO_THROW(io::ReadPointCloudPly(out / "points.ply"));
  const nlohmann::json m = ReadJson(out / "metrics.json");
  EXPECT_EQ(m["interrupted"].get<bool>(), status != 0);
}

TEST_F(StopTest, AReusedFolderKeepsNothingOfTheEarlierRun) {
  const fs::path out = Out("reused");
  fs::create_directories(out / "renders");
  fs::create_directories(out / "report");
  std::ofstream(out / "map.ply") << "an earlier run's map";
  std::ofstream(out / "renders" / "frame_000000.png") << "an earlier render";
  std::ofstream(out / "report" / "report.html") << "an earlier report";
  std::ofstream(out / "notes.txt") << "the user's own file";
  const auto result = RunMgso({"odometry", Sequence().string(), "-o", out.string()});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_FALSE(fs::exists(out / "map.ply"));
  EXPECT_FALSE(fs::exists(out / "renders"));
  EXPECT_FALSE(fs::exists(out / "report"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
  EXPECT_TRUE(fs::exists(out / "trajectory.txt"));
}

}  // namespace
}  // namespace mgso::testing
