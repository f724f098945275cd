// `mgso train` end to end on a small synthetic sequence with ground-truth poses and depth:
// every output is written and parses, the held-out PSNR rises with the iterations, the map
// loads back in the standard 3DGS layout, and bad input is an error naming the problem.

#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mgso/image/image_io.h"
#include "mgso/io/config.h"
#include "mgso/splat/splat_ply.h"
#include "mgso/testing/temp_dir.h"

#include "tests/run_command.h"

namespace mgso::testing {
namespace {

class TrainCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScopedTempDir();
    const auto result = RunMgso({"synth", (dir_->path() / "seq").string(), "--frames", "40",
                                 "--width", "160", "--height", "120"});
    ASSERT_EQ(result.exit_code, 0) << result.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static ScopedTempDir* dir_;
};
ScopedTempDir* TrainCommand::dir_ = nullptr;

TEST_F(TrainCommand, WritesEveryOutputAndImproves) {
  const auto out = dir_->path() / "run";
  const auto result =
      RunMgso({"train", (dir_->path() / "seq").string(), "--output", out.string(), "--iterations",
               "600", "--init", "depth", "--set", "init_points=4000"});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("PSNR"), std::string::npos) << result.output;

  const nlohmann::json metrics = nlohmann::json::parse(io::ReadTextFile(out / "metrics.json"));
  EXPECT_EQ(metrics["iterations"], 600);
  EXPECT_EQ(metrics["test_views"], 5);  // frames 0, 8, 16, 24, 32
  EXPECT_EQ(metrics["train_views"], 35);
  EXPECT_EQ(metrics["width"], 160);
  EXPECT_GT(metrics["iterations_per_s"].get<double>(), 0.0);
  const auto& history = metrics["history"];
  ASSERT_GE(history.size(), 3u);
  // Quality rises along the run and ends well above the initialization's.
  const double first = history.front()["psnr"].get<double>();
  const double last = history.back()["psnr"].get<double>();
  EXPECT_GT(last, first + 1.0) << metrics.dump(2);
  EXPECT_GT(last, 22.0) << metrics.dump(2);
  EXPECT_GT(metrics["ssim"].get<double>(), 0.6);

  const splat::Gaussians map = splat::ReadSplatPly(out / "map.ply");
  EXPECT_EQ(map.size(), metrics["gaussians"].get<int>());
  EXPECT_EQ(std::filesystem::file_size(out / "map.ply"),
            metrics["map_bytes"].get<std::uintmax_t>());
  int renders = 0;
  for (const auto& entry : std::filesystem::directory_iterator(out / "renders")) {
    const ImageRgb8 image = ReadImageRgb(entry.path());
    EXPECT_EQ(image.width(), 320);  // render | ground truth
    EXPECT_EQ(image.height(), 120);
    ++renders;
  }
  EXPECT_EQ(renders, 3);

  // The saved configuration reproduces the run's options.
  const auto again = RunMgso({"train", (dir_->path() / "seq").string(), "--output",
                              (dir_->path() / "again").string(), "--config",
                              (out / "config.yaml").string(), "--iterations", "1"});
  ASSERT_EQ(again.exit_code, 0) << again.output;
}

// A DSO sequence whose exposure time changes: with exposure auto (the exposure times in
// times.txt) every view trains and is evaluated through its gain, so the map holds one
// exposure's colours; off, it averages the exposures and renders every frame at the wrong
// brightness.
TEST(TrainCommandExposure, ExposureTimesTrainOneExposuresColours) {
  ScopedTempDir dir;
  const auto seq = dir.path() / "seq";
  const auto made = RunMgso({"synth", seq.string(), "--frames", "40", "--width", "160", "--height",
                             "120", "--format", "dso", "--exposure-changes"});
  ASSERT_EQ(made.exit_code, 0) << made.output;
  auto train = [&](const std::string& exposure) {
    const auto out = dir.path() / exposure;
    const auto result =
        RunMgso({"train", seq.string(), "--output", out.string(), "--iterations", "400", "--set",
                 "init_points=4000", "--set", "exposure=" + exposure});
    EXPECT_EQ(result.exit_code, 0) << result.output;
    return nlohmann::json::parse(io::ReadTextFile(out / "metrics.json"));
  };
  const nlohmann::json times = train("auto");
  const nlohmann::json off = train("off");
  EXPECT_EQ(times["exposure"], "times");
  EXPECT_EQ(off["exposure"], "off");
  EXPECT_GT(times["psnr"].get<double>(), off["psnr"].get<double>() + 2.0)  // 44.0 vs 40.3
      << times.dump(2) << off.dump(2);
}

// The bar: at least 30 dB held out at 320×240 within 3,000 iterations, rising along
// the run. 500 iterations suffice (measured: 36.5 dB at 300 on 120 frames; docs/splat.md).
TEST(TrainCommandQuality, ThirtyDecibelsAt320x240AndRising) {
  ScopedTempDir dir;
  ASSERT_EQ(RunMgso({"synth", (dir.path() / "seq").string(), "--frames", "48", "--width", "320",
                     "--height", "240"})
                .exit_code,
            0);
  const auto out = dir.path() / "run";
  const auto result = RunMgso({"train", (dir.path() / "seq").string(), "--output", out.string(),
                               "--iterations", "500", "--set", "eval_points=5"});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json metrics = nlohmann::json::parse(io::ReadTextFile(out / "metrics.json"));
  const auto& history = metrics["history"];
  ASSERT_EQ(history.size(), 5u);
  for (std::size_t k = 1; k < history.size(); ++k) {
    EXPECT_GT(history[k]["psnr"].get<double>(), history[k - 1]["psnr"].get<double>())
        << metrics.dump(2);
  }
  EXPECT_GE(metrics["psnr"].get<double>(), 30.0) << metrics.dump(2);
}

TEST_F(TrainCommand, InitializesFromAMapOrAtRandom) {
  const auto first = dir_->path() / "first";
  ASSERT_EQ(RunMgso({"train", (dir_->path() / "seq").string(), "--output", first.string(),
                     "--iterations", "20", "--set", "init_points=500"})
                .exit_code,
            0);
  const auto from_map = RunMgso({"train", (dir_->path() / "seq").string(), "--output",
                                 (dir_->path() / "from_map").string(), "--iterations", "1",
                                 "--init", (first / "map.ply").string()});
  ASSERT_EQ(from_map.exit_code, 0) << from_map.output;
  const nlohmann::json metrics =
      nlohmann::json::parse(io::ReadTextFile(dir_->path() / "from_map" / "metrics.json"));
  EXPECT_EQ(metrics["initial_gaussians"].get<int>(), splat::ReadSplatPly(first / "map.ply").size());

  const auto random = RunMgso({"train", (dir_->path() / "seq").string(), "--output",
                               (dir_->path() / "random").string(), "--iterations", "1", "--init",
                               "random", "--scale", "0.5"});
  ASSERT_EQ(random.exit_code, 0) << random.output;
  const nlohmann::json random_metrics =
      nlohmann::json::parse(io::ReadTextFile(dir_->path() / "random" / "metrics.json"));
  EXPECT_EQ(random_metrics["width"], 80);
  EXPECT_EQ(random_metrics["initial_gaussians"], 20000);
}

TEST_F(TrainCommand, BadInputIsAnError) {
  const auto missing = RunMgso(
      {"train", (dir_->path() / "nothing").string(), "--output", (dir_->path() / "x").string()});
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_NE(missing.output.find("nothing"), std::string::npos) << missing.output;

  const auto scale = RunMgso({"train", (dir_->path() / "seq").string(), "--output",
                              (dir_->path() / "x").string(), "--scale", "0.3"});
  EXPECT_EQ(scale.exit_code, 1) << scale.output;
  EXPECT_NE(scale.output.find("scale"), std::string::npos) << scale.output;

  const auto init =
      RunMgso({"train", (dir_->path() / "seq").string(), "--output", (dir_->path() / "x").string(),
               "--init", (dir_->path() / "no_such.ply").string()});
  EXPECT_EQ(init.exit_code, 1) << init.output;
  EXPECT_NE(init.output.find("no_such.ply"), std::string::npos) << init.output;

  const auto option = RunMgso({"train", (dir_->path() / "seq").string(), "--output",
                               (dir_->path() / "x").string(), "--set", "splat.loss.ssim_weight=2"});
  EXPECT_EQ(option.exit_code, 1) << option.output;
  EXPECT_NE(option.output.find("ssim_weight"), std::string::npos) << option.output;
}

}  // namespace
}  // namespace mgso::testing
