// mgso odometry DATASET [--output DIR] [--format F] [--calib FILE] [--config FILE]
//                       [--set key=value]... [--deterministic]
// Tracking only, no map: writes trajectory.txt, keyframes.txt, points.ply, metrics.json and
// the effective config.yaml to DIR. Ctrl-C, SIGTERM or SIGHUP stops after the current frame
// and still writes every output (exit status 128 + the signal; apps/mgso/interrupt.h).

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "mgso/io/config.h"
#include "mgso/io/open_dataset.h"
#include "mgso/io/point_cloud_ply.h"
#include "mgso/system/odometry_run.h"
#include "mgso/system/output_folder.h"

#include "apps/mgso/commands.h"
#include "apps/mgso/config_args.h"
#include "apps/mgso/interrupt.h"

namespace mgso::app {
namespace {

struct OdometryArgs {
  std::string dataset;
  std::string output = "out/odometry";
  ConfigArgs config;
  bool deterministic = false;
};

int RunOdometryCommand(const OdometryArgs& args) {
  system::SystemConfig config;
  LoadConfig(args.config, config, config.dataset);
  config.Validate();

  auto dataset = io::OpenDataset(args.dataset, config.dataset);
  const InterruptScope interrupt;
  const system::OutputFolder folder(args.output);
  const std::filesystem::path& out = folder.path();
  io::WriteTextFileAtomic(out / "config.yaml", io::OptionsToYaml(config));

  ProgressReporter progress("odometry", dataset->size());
  const system::OdometryRunResult result =
      system::RunOdometry(*dataset, config, args.deterministic, &progress, {}, interrupt.flag());
  if (result.interrupted) {
    spdlog::warn("{} after {} frames: writing what was processed", SignalName(interrupt.signal()),
                 result.frames_read);
  }

  io::WriteTextFileAtomic(out / "trajectory.txt",
                          system::FormatSegmentedTrajectory(result.trajectory));
  io::WriteTextFileAtomic(out / "keyframes.txt",
                          system::FormatSegmentedTrajectory(result.keyframes));
  io::WritePointCloudPly(out / "points.ply", result.points);

  nlohmann::json metrics;
  metrics["dataset"] = args.dataset;
  metrics["format"] = dataset->info().format;
  metrics["frames"] = result.frames_read;
  metrics["interrupted"] = result.interrupted;
  metrics["tracked_frames"] = result.stats.tracked_frames;
  metrics["unreadable_frames"] = result.unreadable_frames;
  metrics["keyframes"] = result.stats.keyframes;
  metrics["segments"] = result.stats.segments;
  metrics["lost"] = result.stats.lost;
  metrics["reinitialized"] = result.stats.segments - 1;
  metrics["failed_initializations"] = result.stats.failed_initializations;
  metrics["points"] = result.points.size();
  metrics["mean_ms_per_frame"] = result.mean_frame_ms;
  metrics["max_ms_per_frame"] = result.max_frame_ms;
  metrics["wall_s"] = result.wall_s;
  metrics["deterministic"] = args.deterministic;
  metrics["timing"] = system::TimingJson(result.timing);
  system::AddTrajectoryMetrics(result.trajectory, dataset->ground_truth(),
                               config.dataset.gt_tolerance_s, &metrics);
  io::WriteTextFileAtomic(out / "metrics.json", metrics.dump(2) + "\n");

  std::printf("frames %d, tracked %d, keyframes %d, segments %d, %.1f ms/frame (max %.1f)\n",
              result.frames_read, result.stats.tracked_frames, result.stats.keyframes,
              result.stats.segments, result.mean_frame_ms, result.max_frame_ms);
  if (metrics.contains("ate_rmse_m")) {
    std::printf("ATE %.4f m over %.2f m of path (%.3f %%), Sim3-aligned per segment\n",
                metrics["ate_rmse_m"].get<double>(), metrics["path_length_m"].get<double>(),
                metrics["ate_percent_of_path"].get<double>());
  }
  std::printf("wrote %s\n", out.string().c_str());
  return interrupt.signal() != 0 ? InterruptedExitStatus(interrupt.signal()) : kExitOk;
}

}  // namespace

Command RegisterOdometryCommand(CLI::App& app) {
  auto args = std::make_shared<OdometryArgs>();
  CLI::App* sub =
      app.add_subcommand("odometry",
                         "Track a dataset with the photometric odometry (no map): trajectory, "
                         "keyframes, points, metrics");
  sub->add_option("dataset", args->dataset, "dataset folder or video file")->required();
  sub->add_option("--output,-o", args->output, "output folder")->capture_default_str();
  AddConfigOptions(sub, &args->config);
  sub->add_flag("--deterministic", args->deterministic,
                "tracking and window optimization in one thread, fixed seeds: "
                "results repeat bit for bit");
  return {sub, [args] { return RunOdometryCommand(*args); }};
}

}  // namespace mgso::app
