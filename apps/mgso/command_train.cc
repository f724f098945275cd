// mgso train DATASET --output DIR [--iterations N] [--init FILE.ply|depth|random]
//                    [--scale S] [--eval-every K] [--config FILE] [--set key=value]...
// Offline 3DGS training on a posed dataset: writes map.ply (standard 3DGS layout),
// metrics.json, renders/ (held-out renders beside their ground truth) and config.yaml.
// Ctrl-C, SIGTERM or SIGHUP stops after the current iteration and writes the map as it is
// (a checkpoint) and its metrics (exit status 128 + the signal; apps/mgso/interrupt.h).

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "mgso/image/image_io.h"
#include "mgso/io/config.h"
#include "mgso/io/open_dataset.h"
#include "mgso/splat/splat_ply.h"
#include "mgso/system/output_folder.h"
#include "mgso/system/train_run.h"

#include "apps/mgso/commands.h"
#include "apps/mgso/config_args.h"
#include "apps/mgso/interrupt.h"

namespace mgso::app {
namespace {

struct TrainArgs {
  std::string dataset;
  std::string output;
  ConfigArgs config;
  std::optional<int> iterations;
  std::optional<std::string> init;
  std::optional<double> scale;
  std::optional<int> eval_every;
};

// Render and ground truth side by side.
ImageRgb8 SideBySide(const ImageRgb8& left, const ImageRgb8& right) {
  ImageRgb8 out(left.width() + right.width(), std::max(left.height(), right.height()));
  for (int y = 0; y < left.height(); ++y)
    for (int x = 0; x < left.width(); ++x)
      for (int c = 0; c < 3; ++c) out(x, y, c) = left(x, y, c);
  for (int y = 0; y < right.height(); ++y)
    for (int x = 0; x < right.width(); ++x)
      for (int c = 0; c < 3; ++c) out(left.width() + x, y, c) = right(x, y, c);
  return out;
}

nlohmann::json Metrics(const TrainArgs& args, const system::TrainConfig& config,
                       const system::TrainRunResult& result, std::uintmax_t map_bytes) {
  nlohmann::json metrics;
  metrics["dataset"] = args.dataset;
  metrics["width"] = result.width;
  metrics["height"] = result.height;
  metrics["train_views"] = result.train_views;
  metrics["test_views"] = result.test_views;
  metrics["held_out"] = result.test_views > 0
                            ? "every " + std::to_string(config.eval_every) + "th frame"
                            : "none (quality on training views)";
  metrics["init"] = config.init;
  metrics["initial_gaussians"] = result.initial_gaussians;
  metrics["gaussians"] = result.gaussians.size();
  metrics["map_bytes"] = map_bytes;
  metrics["map_mb"] = static_cast<double>(map_bytes) / 1e6;  // 10^6 bytes
  metrics["iterations"] = result.iterations;
  metrics["iterations_asked"] = config.iterations;
  metrics["interrupted"] = result.interrupted;
  metrics["train_s"] = result.train_s;
  metrics["iterations_per_s"] = result.train_s > 0 ? result.iterations / result.train_s : 0.0;
  metrics["ms_per_iteration"] =
      result.iterations > 0 ? 1e3 * result.train_s / result.iterations : 0.0;
  metrics["final_loss"] = result.final_loss;
  metrics["scene_extent"] = result.scene_extent;
  // "times": trained and evaluated at each frame's recorded exposure (option exposure).
  metrics["exposure"] = result.exposure_times ? "times" : "off";
  if (!result.history.empty()) {
    metrics["psnr"] = result.history.back().quality.psnr;
    metrics["ssim"] = result.history.back().quality.ssim;
  }
  nlohmann::json history = nlohmann::json::array();
  for (const system::EvaluationPoint& p : result.history) {
    history.push_back({{"iteration", p.iteration},
                       {"gaussians", p.num_gaussians},
                       {"psnr", p.quality.psnr},
                       {"ssim", p.quality.ssim}});
  }
  metrics["history"] = history;
  nlohmann::json timing;
  for (const auto& [name, entry] : result.timing.entries()) {
    timing[name] = {{"count", entry.count}, {"mean_ms", entry.MeanMs()}, {"max_ms", entry.max_ms}};
  }
  metrics["timing"] = timing;
  return metrics;
}

int RunTrainCommand(const TrainArgs& args) {
  system::TrainConfig config;
  LoadConfig(args.config, config, config.dataset);
  if (args.iterations) config.iterations = *args.iterations;
  if (args.init) config.init = *args.init;
  if (args.scale) config.scale = *args.scale;
  if (args.eval_every) config.eval_every = *args.eval_every;
  config.Validate();

  auto dataset = io::OpenDataset(args.dataset, config.dataset);
  const InterruptScope interrupt;
  const system::OutputFolder folder(args.output);
  const std::filesystem::path& out = folder.path();
  std::filesystem::create_directories(out / "renders");
  io::WriteTextFileAtomic(out / "config.yaml", io::OptionsToYaml(config));

  ProgressReporter::Options progress_options;
  progress_options.unit = "it";
  ProgressReporter progress("train", config.iterations, progress_options, stderr);
  const system::TrainRunResult result =
      system::RunTraining(*dataset, config, &progress, interrupt.flag());
  if (result.interrupted) {
    spdlog::warn("{} after {} iterations: writing the map as it is", SignalName(interrupt.signal()),
                 result.iterations);
  }

  splat::WriteSplatPly(out / "map.ply", result.gaussians);
  for (std::size_t k = 0; k < result.renders.size(); ++k) {
    char name[64];
    std::snprintf(name, sizeof(name), "frame_%06d.png", result.render_indices[k]);
    WriteImage(out / "renders" / name,
               SideBySide(result.renders[k].first, result.renders[k].second));
  }
  const nlohmann::json metrics =
      Metrics(args, config, result, std::filesystem::file_size(out / "map.ply"));
  io::WriteTextFileAtomic(out / "metrics.json", metrics.dump(2) + "\n");

  if (metrics.contains("psnr")) {
    std::printf(
        "%d iterations in %.1f s (%.1f it/s), %d Gaussians, held-out PSNR %.2f dB, SSIM %.4f\n",
        result.iterations, result.train_s, metrics["iterations_per_s"].get<double>(),
        result.gaussians.size(), metrics["psnr"].get<double>(), metrics["ssim"].get<double>());
  }
  std::printf("wrote %s\n", out.string().c_str());
  return interrupt.signal() != 0 ? InterruptedExitStatus(interrupt.signal()) : kExitOk;
}

}  // namespace

Command RegisterTrainCommand(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* sub = app.add_subcommand(
      "train", "Train a 3D Gaussian Splatting map on a posed dataset (ground-truth poses)");
  sub->add_option("dataset", args->dataset, "dataset folder")->required();
  sub->add_option("--output,-o", args->output, "output folder")->required();
  sub->add_option("--iterations", args->iterations, "training iterations (default 3000)")
      ->check(NonNegativeInteger());
  sub->add_option("--init", args->init,
                  "initialization: depth (the dataset's depth images), random, or a .ply "
                  "point cloud / 3DGS map (default depth)");
  sub->add_option("--scale", args->scale, "image scale 1/n, e.g. 0.5 (default 1)")
      ->check(InRange(system::kMinTrainScale, 1.0));
  sub->add_option("--eval-every", args->eval_every,
                  "hold out every K-th frame for evaluation (default 8; 0: none)")
      ->check(NonNegativeInteger());
  AddConfigOptions(sub, &args->config);
  return {sub, [args] { return RunTrainCommand(*args); }};
}

}  // namespace mgso::app
