// `mgso eval` end to end on a small synthetic sequence: ATE equals the odometry's own
// metrics.json (the same definition), the render protocol at the ground-truth poses equals
// `mgso train`'s held-out quality on the same frames, LPIPS is null without weights and a
// number with them, reports and tables are written for odometry and map run folders, the
// bench script runs, and bad input is an error naming the file.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mgso/eval/lpips_weights.h"
#include "mgso/image/image_io.h"
#include "mgso/io/config.h"
#include "mgso/testing/temp_dir.h"

#include "tests/run_command.h"

namespace mgso::testing {
namespace {

namespace fs = std::filesystem;

class EvalCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScopedTempDir();
    const std::string seq = (dir_->path() / "seq").string();
    auto result = RunMgso({"synth", seq, "--frames", "40", "--width", "160", "--height", "120"});
    ASSERT_EQ(result.exit_code, 0) << result.output;
    result =
        RunMgso({"odometry", seq, "--output", (dir_->path() / "odo").string(), "--deterministic"});
    ASSERT_EQ(result.exit_code, 0) << result.output;
    result = RunMgso({"train", seq, "--output", (dir_->path() / "train").string(), "--iterations",
                      "300", "--set", "init_points=3000"});
    ASSERT_EQ(result.exit_code, 0) << result.output;
  }
  static void TearDownTestSuite() { delete dir_; }

  static std::string Seq() { return (dir_->path() / "seq").string(); }
  static fs::path Path(const std::string& name) { return dir_->path() / name; }
  // Runs `mgso --log-level error ARGS` and parses its output as JSON.
  static nlohmann::json RunJson(std::vector<std::string> args) {
    args.insert(args.begin(), {"--log-level", "error"});
    const CommandResult result = RunMgso(args);
    EXPECT_EQ(result.exit_code, 0) << result.output;
    try {
      return nlohmann::json::parse(result.output);
    } catch (const nlohmann::json::exception&) {
      ADD_FAILURE() << "not JSON: " << result.output;
      return {};
    }
  }
  static nlohmann::json ReadJson(const fs::path& path) {
    return nlohmann::json::parse(io::ReadTextFile(path));
  }

  static ScopedTempDir* dir_;
};
ScopedTempDir* EvalCommand::dir_ = nullptr;

TEST_F(EvalCommand, AteEqualsTheOdometrysOwnMeasurement) {
  const std::string trajectory = (Path("odo") / "trajectory.txt").string();
  const nlohmann::json ate = RunJson({"eval", "ate", Seq(), trajectory, "--json"});
  const nlohmann::json odometry = ReadJson(Path("odo") / "metrics.json");
  // Both: Sim3 per segment, association within 0.02 s. (The file holds 9 significant digits.)
  EXPECT_NEAR(ate["ate_m"]["rmse"].get<double>(), odometry["ate_rmse_m"].get<double>(), 1e-7);
  EXPECT_EQ(ate["associated_poses"], odometry["ate_frames"]);
  EXPECT_EQ(ate["alignment"], "sim3");
  // The ground-truth file directly, and the other alignments.
  const nlohmann::json file =
      RunJson({"eval", "ate", (Path("seq") / "groundtruth.txt").string(), trajectory, "--json"});
  EXPECT_EQ(file["ate_m"], ate["ate_m"]);
  const nlohmann::json se3 =
      RunJson({"eval", "ate", Seq(), trajectory, "--align", "se3", "--json"});
  EXPECT_GT(se3["ate_m"]["rmse"].get<double>(), ate["ate_m"]["rmse"].get<double>());
  const CommandResult text = RunMgso({"eval", "ate", Seq(), trajectory});
  EXPECT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("ATE"), std::string::npos) << text.output;
}

TEST_F(EvalCommand, RpeInFramesAndSeconds) {
  const std::string trajectory = (Path("odo") / "trajectory.txt").string();
  const nlohmann::json frames = RunJson({"eval", "rpe", Seq(), trajectory, "--json"});
  const int poses = frames["associated_poses"].get<int>();
  EXPECT_EQ(frames["rpe_translation_m"]["count"].get<int>(), poses - 1);
  EXPECT_GT(frames["rpe_rotation_deg"]["rmse"].get<double>(), 0.0);
  const nlohmann::json seconds = RunJson({"eval", "rpe", Seq(), trajectory, "--delta", "0.2",
                                          "--delta-unit", "seconds", "--all-pairs", "--json"});
  EXPECT_GT(seconds["rpe_translation_m"]["count"].get<int>(), poses / 2);
  EXPECT_GT(seconds["rpe_translation_m"]["rmse"].get<double>(), 0.0);
}

// At the ground-truth poses on the held-out frames (index % 8 == 0), the render protocol
// measures what `mgso train` reported for its final map.
TEST_F(EvalCommand, RenderMatchesTrainsHeldOutQuality) {
  const nlohmann::json train = ReadJson(Path("train") / "metrics.json");
  const std::string map = (Path("train") / "map.ply").string();
  const nlohmann::json r = RunJson({"eval", "render", Seq(), "--map", map, "--every", "8",
                                    "--trajectory", (Path("seq") / "groundtruth.txt").string(),
                                    "--save", Path("saved").string(), "--json"});
  EXPECT_EQ(r["frames_evaluated"], train["test_views"]);
  EXPECT_NEAR(r["psnr_db"].get<double>(), train["psnr"].get<double>(), 1e-4);
  EXPECT_NEAR(r["ssim"].get<double>(), train["ssim"].get<double>(), 1e-4);  // float vs double
  EXPECT_TRUE(r["lpips"].is_null());
  EXPECT_NE(r["lpips_note"].get<std::string>().find("no LPIPS weights"), std::string::npos);
  EXPECT_EQ(r["gaussians"], train["gaussians"]);
  EXPECT_EQ(r["map_bytes"], train["map_bytes"]);
  // The 3DGS test layout and the comparisons.
  EXPECT_TRUE(fs::exists(Path("saved") / "renders" / "000008.png"));
  EXPECT_TRUE(fs::exists(Path("saved") / "gt" / "000008.png"));
  EXPECT_EQ(ReadImageRgb(Path("saved") / "compare" / "000008.png").width(), 3 * 160);
  EXPECT_EQ(ReadJson(Path("saved") / "results.json")["psnr_db"], r["psnr_db"]);

  // Every 5th frame (the paper's protocol) at half resolution; the ground truth by default.
  const nlohmann::json half =
      RunJson({"eval", "render", Seq(), "--map", map, "--scale", "0.5", "--json"});
  EXPECT_EQ(half["frames_evaluated"], 8);
  EXPECT_EQ(half["width"], 80);
}

TEST_F(EvalCommand, LpipsWithWeightsFromAFile) {
  const fs::path weights = Path("alex.lpips");
  eval::WriteLpipsWeights(weights, eval::RandomLpipsWeights(eval::LpipsNet::kAlex, 5));
  const std::string map = (Path("train") / "map.ply").string();
  const nlohmann::json r = RunJson({"eval", "render", Seq(), "--map", map, "--every", "16",
                                    "--lpips", weights.string(), "--json"});
  ASSERT_TRUE(r["lpips"].is_number()) << r.dump(2);
  EXPECT_GT(r["lpips"].get<double>(), 0.0);
  EXPECT_NE(r["lpips_note"].get<std::string>().find("alex"), std::string::npos);
  for (const auto& frame : r["frames"]) EXPECT_TRUE(frame["lpips"].is_number());

  const fs::path broken = Path("broken.lpips");
  std::ofstream(broken) << "mgso_lpips 1\nnet alex\nend_header\n";
  const CommandResult bad =
      RunMgso({"eval", "render", Seq(), "--map", map, "--lpips", broken.string()});
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("broken.lpips"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("missing tensor"), std::string::npos) << bad.output;
}

TEST_F(EvalCommand, ReportsAndTable) {
  // An odometry folder: trajectory only.
  const CommandResult odo = RunMgso({"eval", "report", Path("odo").string()});
  ASSERT_EQ(odo.exit_code, 0) << odo.output;
  for (const char* name : {"report.html", "report.md", "report.json", "trajectory_top.png",
                           "trajectory_side.png", "translation_error.png"}) {
    EXPECT_TRUE(fs::exists(Path("odo") / "report" / name)) << name;
  }
  const nlohmann::json odo_report = ReadJson(Path("odo") / "report" / "report.json");
  EXPECT_NEAR(odo_report["summary"]["ate_rmse_m"].get<double>(),
              ReadJson(Path("odo") / "metrics.json")["ate_rmse_m"].get<double>(), 1e-7);
  EXPECT_TRUE(odo_report["summary"]["psnr_db"].is_null());
  const std::string html = io::ReadTextFile(Path("odo") / "report" / "report.html");
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);  // self-contained

  // A map folder (mgso train: no trajectory, rendered at the ground truth).
  const CommandResult train =
      RunMgso({"eval", "report", Path("train").string(), "--every", "8", "--examples", "2"});
  ASSERT_EQ(train.exit_code, 0) << train.output;
  const nlohmann::json train_report = ReadJson(Path("train") / "report" / "report.json");
  EXPECT_NEAR(train_report["summary"]["psnr_db"].get<double>(),
              ReadJson(Path("train") / "metrics.json")["psnr"].get<double>(), 1e-4);
  EXPECT_EQ(train_report["render"]["poses"], "ground-truth");
  EXPECT_GT(train_report["summary"]["map_mb"].get<double>(), 0.0);

  const CommandResult table =
      RunMgso({"eval", "table", Path("odo").string(), Path("train").string()});
  ASSERT_EQ(table.exit_code, 0) << table.output;
  EXPECT_NE(table.output.find("PSNR [dB]"), std::string::npos) << table.output;
  EXPECT_NE(table.output.find("| mean"), std::string::npos) << table.output;
}

TEST_F(EvalCommand, BenchScriptRunsAndFailsClearly) {
  const fs::path script =
      fs::path(__FILE__).parent_path().parent_path() / "scripts" / "bench_sequences.sh";
  const fs::path out = Path("bench");
  // The pipeline command this build may not have yet: a clear error.
  const CommandResult missing =
      RunCommand("bash", {script.string(), "--mgso", MGSO_BINARY, "--command", "no_such_command",
                          "--out", out.string(), Seq()});
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_NE(missing.output.find("no 'no_such_command' command"), std::string::npos)
      << missing.output;
  // With the odometry as the pipeline: one row per sequence.
  const CommandResult bench =
      RunCommand("bash", {script.string(), "--mgso", MGSO_BINARY, "--command", "odometry", "--out",
                          out.string(), Seq(), "--", "--deterministic"});
  ASSERT_EQ(bench.exit_code, 0) << bench.output;
  EXPECT_NE(bench.output.find("| seq "), std::string::npos) << bench.output;
  EXPECT_TRUE(fs::exists(out / "table.md"));
}

TEST_F(EvalCommand, BadInputIsAnErrorNamingTheFile) {
  const std::string trajectory = (Path("odo") / "trajectory.txt").string();
  const CommandResult missing = RunMgso({"eval", "ate", Seq(), Path("none.txt").string()});
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_NE(missing.output.find("none.txt"), std::string::npos) << missing.output;

  const fs::path malformed = Path("malformed.txt");
  std::ofstream(malformed) << "1.0 0 0 0 0 0 0 1\n1.1 0 0 zero 0 0 0 1\n";
  const CommandResult bad_line = RunMgso({"eval", "ate", Seq(), malformed.string()});
  EXPECT_EQ(bad_line.exit_code, 1) << bad_line.output;
  EXPECT_NE(bad_line.output.find("malformed.txt:2"), std::string::npos) << bad_line.output;

  const fs::path shifted = Path("shifted.txt");
  std::ofstream(shifted) << "1001.0 0 0 0 0 0 0 1\n1001.1 1 0 0 0 0 0 1\n1001.2 0 1 0 0 0 0 1\n";
  const CommandResult few = RunMgso({"eval", "ate", Seq(), shifted.string()});
  EXPECT_EQ(few.exit_code, 1) << few.output;
  EXPECT_NE(few.output.find("only 0 of 3 poses"), std::string::npos) << few.output;

  const CommandResult align = RunMgso({"eval", "ate", Seq(), trajectory, "--align", "affine"});
  EXPECT_EQ(align.exit_code, 2) << align.output;  // a usage error

  const CommandResult no_map =
      RunMgso({"eval", "render", Seq(), "--map", Path("none.ply").string()});
  EXPECT_EQ(no_map.exit_code, 1) << no_map.output;
  EXPECT_NE(no_map.output.find("none.ply"), std::string::npos) << no_map.output;

  const CommandResult not_run = RunMgso({"eval", "report", Path("seq").string()});
  EXPECT_EQ(not_run.exit_code, 1) << not_run.output;
  EXPECT_NE(not_run.output.find("not an mgso run folder"), std::string::npos) << not_run.output;

  const CommandResult no_report = RunMgso({"eval", "table", Path("seq").string()});
  EXPECT_EQ(no_report.exit_code, 1) << no_report.output;
  EXPECT_NE(no_report.output.find("mgso eval report"), std::string::npos) << no_report.output;
}

}  // namespace
}  // namespace mgso::testing
