// mgso run DATASET [--output DIR] [--format F] [--calib FILE] [--config FILE]
//                  [--set key=value]... [--realtime|--no-realtime] [--fps F]
//                  [--final-iterations N] [--deterministic]
// The whole MGSO system: tracking and online Gaussian mapping. Writes trajectory.txt,
// keyframes.txt, tracking_latency.txt, map.ply, points.ply, metrics.json, config.yaml and
// renders/ to DIR.
// Ctrl-C, SIGTERM or SIGHUP stops the run and still writes every output for what was
// processed (exit status 128 + the signal; apps/mgso/interrupt.h). Every output is written
// atomically, and the folder is refused while another mgso runs in it
// (mgso/system/output_folder.h).

#include <cstdio>
#include <filesystem>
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
#include "mgso/odometry/front_end/frame_preparer.h"
#include "mgso/splat/splat_ply.h"
#include "mgso/system/odometry_run.h"
#include "mgso/system/output_folder.h"
#include "mgso/system/run_outputs.h"
#include "mgso/system/slam_run.h"
#include "mgso/viewer/viewer_state.h"

#include "apps/mgso/commands.h"
#include "apps/mgso/config_args.h"
#include "apps/mgso/interrupt.h"
#include "apps/mgso/view_options.h"

namespace mgso::app {
namespace {

struct RunArgs {
  std::string dataset;
  std::string output = "out/run";
  ConfigArgs config;
  std::optional<bool> realtime;
  std::optional<int> final_iterations;
  double fps = 0.0;
  bool deterministic = false;
  bool view = false;
  ViewerArgs viewer;
};

// `--view`: the browser viewer of the run while it runs (docs/viewer.md). The run's threads
// only offer it messages (system/live_updates.h); its own threads (ingest, HTTP) run at the
// idle scheduling class.
class LiveViewer {
 public:
  LiveViewer(const ViewerArgs& args, const std::filesystem::path& output,
             const io::Dataset& dataset)
      : state_(output, std::filesystem::absolute(output).lexically_normal().filename().string(),
               odometry::FramePreparer(dataset.info()).camera()),
        server_(state_, ServerOptionsFrom(args, /*live=*/true)) {
    server_.Start();
    AnnounceViewer(server_);
    ingest_.emplace(state_, channel_);
  }
  // Pages still fetching what the run's end sent are served before the process ends.
  ~LiveViewer() { server_.Linger(std::chrono::seconds(1), std::chrono::seconds(5)); }
  system::LiveChannel* channel() { return &channel_; }
  // The run has ended: its final map goes to the page (waiting for room: no thread of the
  // run is left to hold up), the event streams end. The page stays served until the
  // command returns.
  void Finish(const system::SlamRunResult& result) {
    if (result.map_segment >= 0) {
      channel_.queue.Push(system::LiveMap{result.map_segment, result.mapping_iterations, result.map,
                                          result.map_ids});
    }
    system::LiveStats totals;  // the run's own counts, the page's last word
    totals.totals = true;
    totals.frames_read = result.frames_read;
    totals.tracked = result.frames_tracked_in;
    totals.dropped = result.dropped_frames;
    totals.keyframes = result.odometry_stats.keyframes;
    totals.gaussians = result.map.size();
    totals.iterations = result.mapping_iterations;
    channel_.queue.Push(totals);
    ingest_.reset();
  }

 private:
  system::LiveChannel channel_;
  viewer::ViewerState state_;
  viewer::ViewerServer server_;
  std::optional<viewer::LiveIngest> ingest_;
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
      },
      &result.map_exposures);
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
  // The handlers stay until the outputs are written: a signal while writing is a request
  // like any other (a second one stops at once; every file is whole or absent).
  InterruptScope interrupt;
  const system::OutputFolder folder(args.output);
  const std::filesystem::path& out = folder.path();
  io::WriteTextFileAtomic(out / "config.yaml", io::OptionsToYaml(config));
  std::optional<LiveViewer> live_viewer;
  if (args.view) {
    live_viewer.emplace(args.viewer, out, *dataset);
    options.live = live_viewer->channel();
  }

  system::SlamRunResult result;
  {
    options.stop = interrupt.flag();
    ProgressReporter progress("run", dataset->size());
    result = system::RunSlam(*dataset, config, options, &progress);
  }
  if (live_viewer) live_viewer->Finish(result);
  // Frames the run got to: tracked, dropped in real time, or passed over by the initializer
  // (frames_read also counts those still queued when a stop came).
  const int frames_processed =
      result.frames_tracked_in + result.dropped_frames + result.initializer_skipped_frames;
  if (result.interrupted) {
    spdlog::warn("{} after {} frames: writing what was processed", SignalName(interrupt.signal()),
                 frames_processed);
  }

  io::WriteTextFileAtomic(out / "trajectory.txt",
                          system::FormatSegmentedTrajectory(result.trajectory));
  io::WriteTextFileAtomic(out / "keyframes.txt",
                          system::FormatSegmentedTrajectory(result.keyframes));
  io::WriteTextFileAtomic(out / "tracking_latency.txt",
                          system::FormatLatencies(result.frame_latencies));
  io::WritePointCloudPly(out / "points.ply", result.points);
  splat::WriteSplatPly(out / "map.ply", result.map);
  // The frames' exposures relative to the map's colours: what a render must be compared at.
  if (config.mapping.exposure != "off") {
    io::WriteTextFileAtomic(out / "exposure.txt", eval::FormatExposures(result.map_exposures));
  }
  const std::uintmax_t map_bytes = std::filesystem::file_size(out / "map.ply");

  nlohmann::json metrics;
  metrics["dataset"] = std::filesystem::absolute(args.dataset).string();  // for mgso eval report
  system::AddRunMetrics(result, options, config, dataset->info(), map_bytes, &metrics);
  system::AddTrajectoryMetrics(result.trajectory, dataset->ground_truth(),
                               config.system.dataset.gt_tolerance_s, &metrics);
  metrics["render_eval"] = EvaluateMap(*dataset, config, result, out / "renders");
  if (metrics["render_eval"].contains("ssim")) {
    metrics["psnr_db"] = metrics["render_eval"]["psnr_db"];
    metrics["ssim"] = metrics["render_eval"]["ssim"];
  }
  metrics["frames_processed"] = frames_processed;
  metrics["peak_rss_mb"] = PeakRssMb();
  io::WriteTextFileAtomic(out / "metrics.json", metrics.dump(2) + "\n");

  std::printf(
      "frames %d (dropped %d, %d passed over while initializing), keyframes %d, tracking %.0f fps, "
      "%d mapping iterations, "
      "%d Gaussians (%.2f MB), %.1f s\n",
      frames_processed, result.dropped_frames, result.initializer_skipped_frames,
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
  return interrupt.signal() != 0 ? InterruptedExitStatus(interrupt.signal()) : kExitOk;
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
                  "inputs without timestamps (image folders)")
      ->check(InRange(kMinRateHz, kMaxRateHz));
  sub->add_option("--final-iterations", args->final_iterations,
                  "training iterations after the last frame (default run.final_iterations)")
      ->check(NonNegativeInteger());
  sub->add_flag("--deterministic", args->deterministic,
                "one thread, fixed training iterations per frame: results repeat bit for bit");
  sub->add_flag("--view", args->view,
                "serve the live browser viewer while the run runs (prints its address)");
  AddViewerOptions(sub, &args->viewer);
  return {sub, [args] { return RunRunCommand(*args); }};
}

}  // namespace mgso::app
