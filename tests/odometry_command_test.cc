// `mgso odometry` end to end: every output file is written and parses, the trajectory covers
// the tracked frames, metrics are present and sane, the saved config reads back, and bad
// input is an error naming the problem.

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mgso/io/config.h"
#include "mgso/io/point_cloud_ply.h"
#include "mgso/io/trajectory.h"
#include "mgso/testing/temp_dir.h"

#include "tests/run_command.h"

namespace mgso::testing {
namespace {

class OdometryCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScopedTempDir();
    const auto result = RunMgso({"synth", (dir_->path() / "seq").string(), "--frames", "45",
                                 "--width", "320", "--height", "240"});
    ASSERT_EQ(result.exit_code, 0) << result.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static ScopedTempDir* dir_;
};
ScopedTempDir* OdometryCommand::dir_ = nullptr;

TEST_F(OdometryCommand, WritesEveryOutput) {
  const auto out = dir_->path() / "run";
  const auto result = RunMgso(
      {"odometry", (dir_->path() / "seq").string(), "--output", out.string(), "--deterministic"});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("ATE"), std::string::npos) << result.output;

  const auto trajectory = io::ReadTumTrajectory(out / "trajectory.txt");
  const auto keyframes = io::ReadTumTrajectory(out / "keyframes.txt");
  EXPECT_GT(trajectory.size(), 30u);  // all frames after the initializer's
  EXPECT_LE(trajectory.size(), 45u);
  EXPECT_GE(keyframes.size(), 3u);
  EXPECT_LT(keyframes.size(), trajectory.size());
  // Input timestamps (the synthetic TUM layout starts at 1 s, 30 fps).
  EXPECT_GE(trajectory.front().timestamp, 1.0);
  EXPECT_LE(trajectory.back().timestamp, 1.0 + 44 / 30.0 + 1e-6);

  const auto points = io::ReadPointCloudPly(out / "points.ply");
  EXPECT_GT(points.size(), 500u);
  for (const auto& p : points) ASSERT_TRUE(p.position.allFinite());

  std::ifstream metrics_file(out / "metrics.json");
  const nlohmann::json metrics = nlohmann::json::parse(metrics_file);
  EXPECT_EQ(metrics["frames"], 45);
  EXPECT_EQ(metrics["keyframes"].get<int>(), static_cast<int>(keyframes.size()));
  EXPECT_EQ(metrics["lost"], 0);
  EXPECT_EQ(metrics["reinitialized"], 0);
  EXPECT_GT(metrics["mean_ms_per_frame"].get<double>(), 0.0);
  EXPECT_GE(metrics["max_ms_per_frame"].get<double>(), metrics["mean_ms_per_frame"].get<double>());
  ASSERT_TRUE(metrics.contains("ate_rmse_m"));
  EXPECT_LT(metrics["ate_rmse_m"].get<double>(), 0.01);

  // The effective config reads back and reproduces the run.
  const auto again = dir_->path() / "again";
  const auto rerun =
      RunMgso({"odometry", (dir_->path() / "seq").string(), "--output", again.string(), "--config",
               (out / "config.yaml").string(), "--deterministic"});
  ASSERT_EQ(rerun.exit_code, 0) << rerun.output;
  EXPECT_EQ(io::ReadTextFile(out / "trajectory.txt"), io::ReadTextFile(again / "trajectory.txt"));
}

TEST_F(OdometryCommand, BadInputIsAnError) {
  const auto missing = RunMgso(
      {"odometry", (dir_->path() / "nothing").string(), "--output", (dir_->path() / "x").string()});
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_NE(missing.output.find("nothing"), std::string::npos) << missing.output;
  const auto bad_option =
      RunMgso({"odometry", (dir_->path() / "seq").string(), "--set", "odometry.tracker.huber=-1"});
  EXPECT_EQ(bad_option.exit_code, 1) << bad_option.output;
  EXPECT_NE(bad_option.output.find("huber"), std::string::npos) << bad_option.output;
  const auto unknown =
      RunMgso({"odometry", (dir_->path() / "seq").string(), "--set", "odometry.no_such_option=1"});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.output.find("no_such_option"), std::string::npos) << unknown.output;
}

}  // namespace
}  // namespace mgso::testing
