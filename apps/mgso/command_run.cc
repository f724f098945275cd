// mgso run DATASET [--output DIR] [--format F] [--calib FILE] [--config FILE]
//                  [--set key=value]... [--realtime|--no-realtime] [--fps F]
//                  [--final-iterations N] [--deterministic]
// The whole MGSO system: tracking and online Gaussian mapping. Writes trajectory.txt,
// keyframes.txt, tracking_latency.txt, map.ply, points.ply, metrics.json, config.yaml and
// renders/ to DIR.
// Ctrl-C stops the run and still writes every output for what was processed.

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "mgso/eval/plots.h"
#include "mgso/eval/render_evaluation.h"
#include "mgso/image/image_io.h"
#include "mgso/io/config.h"
#include "mgso/io/open_dataset.h"
#include "mgso/splat/splat_ply.h"
#include "mgso/system/odometry_run.h"
#include "mgso/system/slam_run.h"

#include "apps/mgso/commands.h"
#include "apps/mgso/config_args.h"

namespace mgso::app {
namespace {

// One line per frame handed to the tracker: its id, timestamp, tracking latency and
// whether it was released on demand (the clock held for an initialization).
std::string FormatLatencies(const std::vector<system::FrameLatency>& latencies) {
  std::string text = "# frame_id timestamp latency_ms on_demand\n";
  for (const system::FrameLatency& f : latencies) {
    text +=
        fmt::format("{} {:.6f} {:.3f} {}\n", f.frame_id, f.timestamp, f.ms, f.on_demand ? 1 : 0);
  }
  return text;
}

// The one piece of process-wide state: set by SIGINT, read by the run (signal handlers can
// reach nothing else).
std::atomic<bool> g_interrupted{false};

extern "C" void OnInterrupt(int /*signal*/) { g_interrupted.store(true); }

// Installs OnInterrupt for the life of a run, then restores the previous handler.
class InterruptScope {
 public:
  InterruptScope() {
    g_interrupted.store(false);
    previous_ = std::signal(SIGINT, OnInterrupt);
  }
  ~InterruptScope() { std::signal(SIGINT, previous_); }
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

 private:
  void (*previous_)(int) = SIG_DFL;
};

struct RunArgs {
  std::string dataset;
  std::string output = "out/run";
  ConfigArgs config;
  std::optional<bool> realtime;
  std::optional<int> final_iterations;
  double fps = 0.0;
  bool deterministic = false;
};

// Video files and live cameras run in real time unless told otherwise; datasets do not.
bool RealtimeByDefault(const std::string& format) {
  return format == "video" || format == "camera";
}

// The estimated poses of the map's segment, for rendering at them.
eval::SegmentedTrajectory MapSegmentPoses(const system::SlamRunResult& result) {
  eval::SegmentedTrajectory trajectory;
  trajectory.source = "trajectory.txt";
  eval::TrajectorySegment segment;
  segment.id = result.map_segment;
  for (const odometry::TrajectoryEntry& e : result.trajectory) {
    if (e.segment == result.map_segment) segment.poses.push_back({e.timestamp, e.world_from_cam});
  }
  trajectory.segments.push_back(std::move(segment));
  return trajectory;
}

// PSNR/SSIM of the map rendered at the estimated poses of every eval_every-th frame (the
// paper's protocol); the first `renders` of them are written as input | render | error.
nlohmann::json EvaluateMap(io::Dataset& dataset, const system::SlamConfig& config,
                           const system::SlamRunResult& result,
                           const std::filesystem::path& renders_dir) {
  nlohmann::json out;
  if (result.map.size() == 0 || result.map_segment < 0) {
    out["psnr_db"] = nullptr;
    out["note"] = "no map";
    return out;
  }
  eval::SegmentedTrajectory poses = MapSegmentPoses(result);
  if (poses.segments.front().poses.empty()) {  // e.g. its segment was lost at once
    out["psnr_db"] = nullptr;
    out["note"] = "no tracked frame in the map's segment";
    return out;
  }
  eval::RenderEvalOptions options;
  options.every = config.run.eval_every;
  options.first_frame = config.system.first_frame;
  options.last_frame = config.system.last_frame;
  options.render = config.mapping.trainer.render;
  std::filesystem::create_directories(renders_dir);
  int written = 0;
  const eval::RenderEvaluation evaluation = eval::EvaluateRenders(
      dataset, result.map, poses, options, nullptr,
      [&](const eval::FrameQuality& q, const ImageRgb8& render, const ImageRgb8& reference) {
        if (written >= config.run.renders) return;
        char name[64];
        std::snprintf(name, sizeof(name), "frame_%06d.png", q.index);
        char caption[128];
        std::snprintf(caption, sizeof(caption), "frame %d: input | render | error  %.2f dB",
                      q.index, q.psnr);
        WriteImage(renders_dir / name, eval::RenderComparison(reference, render, caption));
        ++written;
      });
  out["psnr_db"] = evaluation.psnr;
  out["ssim"] = evaluation.ssim;
  out["frames"] = evaluation.frames.size();
  out["frames_without_pose"] = evaluation.without_pose;
  out["every"] = config.run.eval_every;
  nlohmann::json per_frame = nlohmann::json::array();
  for (const eval::FrameQuality& q : evaluation.frames) {
    per_frame.push_back({{"frame", q.index}, {"psnr_db", q.psnr}, {"ssim", q.ssim}});
  }
  out["per_frame"] = std::move(per_frame);
  return out;
}

int RunRunCommand(const RunArgs& args) {
  system::SlamConfig config;
  LoadConfig(args.config, config, config.system.dataset);
  // --fps is also the input's rate where it has no timestamps (an image folder).
  if (args.fps != 0.0) config.system.dataset.fps = args.fps;
  if (args.final_iterations) config.run.final_iterations = *args.final_iterations;
  config.Validate();

  auto dataset = io::OpenDataset(args.dataset, config.system.dataset);
  system::SlamRunOptions options;
  options.deterministic = args.deterministic;
  options.realtime =
      !args.deterministic && args.realtime.value_or(RealtimeByDefault(dataset->info().format));
  options.fps = args.fps;
  const std::filesystem::path out(args.output);
  std::filesystem::create_directories(out);
  io::WriteTextFileAtomic(out / "config.yaml", io::OptionsToYaml(config));

  system::SlamRunResult result;
  {
    InterruptScope interrupt;
    options.stop = &g_interrupted;
    ProgressReporter progress("run", dataset->size());
    result = system::RunSlam(*dataset, config, options, &progress);
  }
  if (result.interrupted) spdlog::warn("interrupted: writing what was processed");

  io::WriteTextFileAtomic(out / "trajectory.txt",
                          system::FormatSegmentedTrajectory(result.trajectory));
  io::WriteTextFileAtomic(out / "keyframes.txt",
                          system::FormatSegmentedTrajectory(result.keyframes));
  io::WriteTextFileAtomic(out / "tracking_latency.txt", FormatLatencies(result.frame_latencies));
  io::WritePointCloudPly(out / "points.ply", result.points);
  splat::WriteSplatPly(out / "map.ply", result.map);
  const std::uintmax_t map_bytes = std::filesystem::file_size(out / "map.ply");

  nlohmann::json metrics;
  metrics["dataset"] = std::filesystem::absolute(args.dataset).string();  // for mgso eval report
  metrics["format"] = dataset->info().format;
  metrics["realtime"] = options.realtime;
  metrics["deterministic"] = options.deterministic;
  metrics["interrupted"] = result.interrupted;
  metrics["points_mode"] = config.system.points.mode;
  metrics["frames"] = result.frames_read;
  metrics["tracked_frames"] = result.odometry_stats.tracked_frames;
  metrics["dropped_frames"] = result.dropped_frames;
  metrics["unreadable_frames"] = result.unreadable_frames;
  metrics["initializer_skipped_frames"] = result.initializer_skipped_frames;
  metrics["playback"] = {{"preloaded_frames", result.preloaded_frames},
                         {"preload_s", result.preload_s},
                         {"clock_held_s", result.clock_held_s}};
  metrics["keyframes"] = result.odometry_stats.keyframes;
  metrics["segments"] = result.odometry_stats.segments;
  metrics["lost"] = result.odometry_stats.lost;
  metrics["failed_initializations"] = result.odometry_stats.failed_initializations;
  metrics["tracking_fps"] = result.tracking_fps;
  metrics["mapping_iterations"] = result.mapping_iterations;
  metrics["final_iterations"] = result.final_iterations;
  metrics["mapping_iterations_per_s"] =
      result.wall_s > 0.0 ? result.mapping_iterations / result.wall_s : 0.0;
  metrics["num_gaussians"] = result.map.size();
  metrics["map_segment"] = result.map_segment;
  metrics["map_bytes"] = map_bytes;
  metrics["map_mb"] = static_cast<double>(map_bytes) / 1e6;  // 10^6 bytes
  metrics["points"] = result.points.size();
  metrics["dropped_events"] = result.dropped_events;
  metrics["deferred_events"] = result.deferred_events;
  metrics["tracking_latency_ms"] = {{"frames", result.latency.frames},
                                    {"p50", result.latency.p50_ms},
                                    {"p95", result.latency.p95_ms},
                                    {"max", result.latency.max_ms},
                                    {"mean", result.latency.mean_ms}};
  metrics["thread_cpu_s"] = {
      {"reader", result.cpu.reader_s},     {"tracking", result.cpu.tracking_s},
      {"back_end", result.cpu.back_end_s}, {"densify", result.back_end.points_cpu_s},
      {"mapping", result.cpu.mapping_s},   {"final_iterations_wall", result.cpu.final_s}};
  metrics["load_shedding"] = {
      {"frames_at_level", result.shedding.frames_at_level},
      {"max_level", result.shedding.max_level},
      {"level_changes", result.shedding.level_changes},
      {"mapper_paused_s", result.mapper_paused_s},
      {"mapper_yielded_to_densification_s", result.mapper_yielded_s},
      {"back_end",
       {{"demoted_keyframes", result.back_end.demoted_keyframes},
        {"skipped_traces", result.back_end.skipped_traces},
        {"throttled_frames", result.back_end.throttled_frames},
        {"skipped_point_traces", result.back_end.skipped_point_traces},
        {"throttled_point_events", result.back_end.throttled_point_events},
        {"reduced_budget_frames", result.back_end.reduced_budget_frames},
        {"stale_reference_waits", result.back_end.stale_reference_waits},
        {"stale_reference_wait_s", result.back_end.stale_reference_wait_s},
        {"first_reference_waits", result.back_end.first_reference_waits},
        {"first_reference_wait_s", result.back_end.first_reference_wait_s}}}};
  metrics["wall_s"] = result.wall_s;
  metrics["stream_s"] = result.stream_s;
  const mapping::MapperStats& ms = result.mapper_stats;
  metrics["mapping"] = {{"gaussians_seeded", ms.gaussians_seeded},
                        {"seeding_passes", ms.seeding_passes},
                        {"seeding_coalesced", ms.seeding_coalesced},
                        {"seeding_skipped", ms.seeding_skipped},
                        {"points_considered", ms.points_considered},
                        {"points_covered", ms.points_covered},
                        {"seeding_ms", ms.seeding_ms},
                        {"densify_steps", ms.densify_steps},
                        {"cloned", ms.cloned},
                        {"split", ms.split},
                        {"pruned", ms.pruned},
                        {"iterations_per_level", ms.iterations_per_level}};
  metrics["timing"] = {{"odometry", system::TimingJson(result.odometry_timing)},
                       {"mapping", system::TimingJson(result.mapper_timing)}};
  system::AddTrajectoryMetrics(result.trajectory, dataset->ground_truth(),
                               config.system.dataset.gt_tolerance_s, &metrics);
  metrics["render_eval"] = EvaluateMap(*dataset, config, result, out / "renders");
  if (metrics["render_eval"].contains("ssim")) {
    metrics["psnr_db"] = metrics["render_eval"]["psnr_db"];
    metrics["ssim"] = metrics["render_eval"]["ssim"];
  }
  metrics["peak_rss_mb"] = PeakRssMb();
  io::WriteTextFileAtomic(out / "metrics.json", metrics.dump(2) + "\n");

  std::printf(
      "frames %d (dropped %d, %d passed over while initializing), keyframes %d, tracking %.0f fps, "
      "%d mapping iterations, "
      "%d Gaussians (%.2f MB), %.1f s\n",
      result.frames_read, result.dropped_frames, result.initializer_skipped_frames,
      result.odometry_stats.keyframes, result.tracking_fps, result.mapping_iterations,
      result.map.size(), static_cast<double>(map_bytes) / 1e6, result.wall_s);
  std::printf(
      "tracking latency p50 %.1f ms, p95 %.1f ms, max %.1f ms; load shedding max level %d "
      "(frames at levels 1-3: %d, %d, %d)\n",
      result.latency.p50_ms, result.latency.p95_ms, result.latency.max_ms,
      result.shedding.max_level, result.shedding.frames_at_level[1],
      result.shedding.frames_at_level[2], result.shedding.frames_at_level[3]);
  if (metrics.contains("ate_rmse_m")) {
    std::printf("ATE %.4f m (%.3f %% of the path), Sim3-aligned per segment\n",
                metrics["ate_rmse_m"].get<double>(), metrics["ate_percent_of_path"].get<double>());
  }
  if (metrics.contains("psnr_db") && !metrics["psnr_db"].is_null()) {
    std::printf("map at the estimated poses, every %d frames: PSNR %.2f dB, SSIM %.4f\n",
                config.run.eval_every, metrics["psnr_db"].get<double>(),
                metrics["ssim"].get<double>());
  }
  std::printf("wrote %s\n", out.string().c_str());
  return kExitOk;
}

}  // namespace

Command RegisterRunCommand(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* sub = app.add_subcommand(
      "run", "The MGSO system: tracking and online 3DGS mapping; trajectory, map, points, metrics");
  sub->add_option("dataset", args->dataset, "dataset folder or video file")->required();
  sub->add_option("--output,-o", args->output, "output folder")->capture_default_str();
  AddConfigOptions(sub, &args->config, /*with_fps=*/false);
  sub->add_flag(
      "--realtime,!--no-realtime", args->realtime,
      "feed frames at the dataset's rate by the wall clock, skipping (and counting) those the "
      "tracker cannot keep up with (default for video and camera input)");
  sub->add_option("--fps", args->fps,
                  "real-time rate (default: the dataset's timestamps), and the frame rate of "
                  "inputs without timestamps (image folders)");
  sub->add_option("--final-iterations", args->final_iterations,
                  "training iterations after the last frame (default run.final_iterations)");
  sub->add_flag("--deterministic", args->deterministic,
                "one thread, fixed training iterations per frame: results repeat bit for bit");
  return {sub, [args] { return RunRunCommand(*args); }};
}

}  // namespace mgso::app
