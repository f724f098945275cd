// mgso eval ate GT EST [--align sim3|se3|none] [--max-time-diff S] [--whole] [--json]
// mgso eval rpe GT EST [--align ...] [--delta D] [--delta-unit frames|seconds] [--all-pairs]
// mgso eval render DATASET --map map.ply [--trajectory traj.txt] [--every 5] [--scale S]
//                  [--lpips WEIGHTS] [--save DIR] [--json]
// mgso eval report RUN_DIR [--output DIR] [--dataset D] [--lpips WEIGHTS] [--every 5]
// mgso eval table RUN_DIR... [--json]
// The paper's measurements (docs/eval.md): trajectory accuracy against ground truth, the
// render protocol on a 3DGS map, reports with plots, and the table of several runs.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mgso/eval/lpips.h"
#include "mgso/eval/plots.h"
#include "mgso/eval/render_evaluation.h"
#include "mgso/eval/report.h"
#include "mgso/eval/trajectory_evaluation.h"
#include "mgso/image/image_io.h"
#include "mgso/io/config.h"
#include "mgso/io/open_dataset.h"
#include "mgso/splat/splat_ply.h"
#include "mgso/util/error.h"

#include "apps/mgso/commands.h"

namespace mgso::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct TrajectoryArgs {
  std::string reference;
  std::string estimate;
  eval::TrajectoryEvalOptions options;
  bool whole = false;  // one alignment for all segments
  bool json = false;
};

struct RenderArgs {
  std::string dataset;
  std::string map;
  std::string trajectory;
  std::string format;
  std::string calibration;
  std::string exposure;  // exposure.txt of the run (frame = gain · map + offset)
  std::string lpips_weights;
  std::string save;
  eval::RenderEvalOptions options;
  eval::LpipsOptions lpips;
  std::vector<std::string> overrides;
  bool json = false;
};

struct ReportArgs {
  std::string run_dir;
  std::string output;
  std::optional<double> scale;
  eval::ReportOptions options;
  bool no_render = false;
  bool json = false;
};

struct TableArgs {
  std::vector<std::string> runs;
  bool json = false;
};

json StatsJson(const eval::ErrorStatistics& s) {
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"std", s.std},     {"min", s.min},   {"max", s.max}};
}

void PrintStats(const char* name, const char* unit, const eval::ErrorStatistics& s) {
  std::printf("%-16s rmse %.6g  mean %.6g  median %.6g  std %.6g  min %.6g  max %.6g %s (%d)\n",
              name, s.rmse, s.mean, s.median, s.std, s.min, s.max, unit, s.count);
}

eval::TrajectoryEvaluation EvaluateFiles(const TrajectoryArgs& args,
                                         std::string* reference_source) {
  eval::TrajectoryEvalOptions options = args.options;
  options.per_segment = !args.whole;
  options.Validate();
  const std::vector<io::TimedPose> reference =
      eval::ReadReferenceTrajectory(args.reference, reference_source);
  const eval::SegmentedTrajectory estimate = io::ReadSegmentedTrajectory(args.estimate);
  return eval::EvaluateTrajectory(estimate, reference, *reference_source, options);
}

json TrajectoryJson(const TrajectoryArgs& args, const std::string& reference_source,
                    const eval::TrajectoryEvaluation& e) {
  json segments = json::array();
  for (const eval::SegmentEvaluation& s : e.segments) {
    segments.push_back({{"segment", s.segment},
                        {"poses", s.num_estimated},
                        {"associated", s.ate.num_poses},
                        {"scale", s.ate.alignment.scale()},
                        {"ate_rmse_m", s.ate.rmse},
                        {"path_length_m", s.ate.path_length}});
  }
  return {{"estimate", args.estimate},
          {"reference", reference_source},
          {"alignment", e.alignment},
          {"max_time_difference_s", args.options.max_time_difference_s},
          {"estimated_poses", e.num_estimated},
          {"associated_poses", e.num_associated},
          {"path_length_m", e.path_length},
          {"segments", segments},
          {"skipped_segments", e.skipped_segments}};
}

void PrintHeader(const TrajectoryArgs& args, const eval::TrajectoryEvaluation& e) {
  std::printf("%d of %d poses associated within %g s; alignment %s; %zu segment(s)",
              e.num_associated, e.num_estimated, args.options.max_time_difference_s,
              e.alignment.c_str(), e.segments.size());
  if (!e.skipped_segments.empty()) {
    std::printf(", %zu skipped (fewer than 3 poses)", e.skipped_segments.size());
  }
  std::printf("\n");
}

int RunAte(const TrajectoryArgs& args) {
  std::string reference_source;
  const eval::TrajectoryEvaluation e = EvaluateFiles(args, &reference_source);
  if (args.json) {
    json out = TrajectoryJson(args, reference_source, e);
    out["ate_m"] = StatsJson(e.ate);
    std::printf("%s\n", out.dump(2).c_str());
    return kExitOk;
  }
  PrintHeader(args, e);
  PrintStats("ATE", "m", e.ate);
  std::printf("path length %.4f m; ATE RMSE %.4g %% of the path\n", e.path_length,
              e.path_length > 0 ? 100.0 * e.ate.rmse / e.path_length : 0.0);
  return kExitOk;
}

int RunRpe(const TrajectoryArgs& args) {
  std::string reference_source;
  const eval::TrajectoryEvaluation e = EvaluateFiles(args, &reference_source);
  if (args.json) {
    json out = TrajectoryJson(args, reference_source, e);
    out["delta"] = args.options.rpe_delta;
    out["delta_unit"] = args.options.rpe_unit;
    out["all_pairs"] = args.options.rpe_all_pairs;
    out["rpe_translation_m"] = StatsJson(e.rpe_translation);
    out["rpe_rotation_deg"] = StatsJson(e.rpe_rotation_deg);
    std::printf("%s\n", out.dump(2).c_str());
    return kExitOk;
  }
  if (e.rpe_translation.count == 0) {
    throw InputError(args.estimate, "no pose pair is " + std::to_string(args.options.rpe_delta) +
                                        " " + args.options.rpe_unit + " apart: lower --delta");
  }
  PrintHeader(args, e);
  std::printf("pairs %g %s apart%s\n", args.options.rpe_delta, args.options.rpe_unit.c_str(),
              args.options.rpe_all_pairs ? ", all pairs" : ", consecutive");
  PrintStats("RPE translation", "m", e.rpe_translation);
  PrintStats("RPE rotation", "deg", e.rpe_rotation_deg);
  return kExitOk;
}

void SaveFrame(const fs::path& dir, const eval::FrameQuality& q, const ImageRgb8& render,
               const ImageRgb8& input) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", q.index);
  // 3DGS's test layout (renders/ and gt/ with the same names): its metrics.py can be run on it.
  WriteImage(dir / "renders" / name, render);
  WriteImage(dir / "gt" / name, input);
  WriteImage(dir / "compare" / name, eval::RenderComparison(input, render, eval::RenderCaption(q)));
}

json RenderJson(const RenderArgs& args, const eval::RenderEvaluation& r, const eval::MapSize& size,
                const std::string& poses) {
  json out = eval::RenderEvaluationJson(r);
  out["dataset"] = args.dataset;
  out["map"] = args.map;
  out["poses"] = poses;
  out["every"] = args.options.every;
  out["scale"] = args.options.scale;
  out["frames_on_stride"] = r.candidates;
  out["gaussians"] = size.gaussians;
  out["map_bytes"] = size.bytes;
  out["map_mb"] = size.megabytes();
  return out;
}

int RunRender(RenderArgs args) {
  ApplyOverrides(args.options, args.overrides);
  args.options.Validate();
  io::DatasetOptions dataset_options;
  if (!args.format.empty()) dataset_options.format = args.format;
  if (!args.calibration.empty()) dataset_options.calibration = args.calibration;
  auto dataset = io::OpenDataset(args.dataset, dataset_options);
  const eval::MapSize size = eval::ReadMapSize(args.map);
  const splat::Gaussians map = splat::ReadSplatPly(args.map);
  eval::SegmentedTrajectory poses;
  std::string poses_name = args.trajectory;
  if (!args.trajectory.empty()) {
    poses = io::ReadSegmentedTrajectory(args.trajectory);
  } else {
    if (dataset->ground_truth().empty()) {
      throw InputError(args.dataset, "has no ground truth: give the poses with --trajectory");
    }
    poses = {dataset->info().ground_truth_source, {{0, dataset->ground_truth()}}};
    poses_name = "ground truth (" + dataset->info().ground_truth_source + ")";
  }
  std::unique_ptr<eval::Lpips> lpips;
  if (!args.lpips_weights.empty()) {
    lpips = std::make_unique<eval::Lpips>(eval::Lpips::Load(args.lpips_weights, args.lpips));
  }
  eval::RenderFrameCallback save;
  if (!args.save.empty()) {
    for (const char* sub : {"renders", "gt", "compare"})
      fs::create_directories(fs::path(args.save) / sub);
    save = [&](const eval::FrameQuality& q, const ImageRgb8& render, const ImageRgb8& input) {
      SaveFrame(args.save, q, render, input);
    };
  }
  std::vector<eval::FrameExposure> exposures;
  if (!args.exposure.empty()) exposures = eval::ReadExposures(args.exposure);
  const eval::RenderEvaluation r =
      eval::EvaluateRenders(*dataset, map, poses, args.options, lpips.get(), save,
                            exposures.empty() ? nullptr : &exposures);
  const json out = RenderJson(args, r, size, poses_name);
  if (!args.save.empty())
    io::WriteTextFileAtomic(fs::path(args.save) / "results.json", out.dump(2) + "\n");
  if (args.json) {
    std::printf("%s\n", out.dump(2).c_str());
    return kExitOk;
  }
  std::printf("%zu of %d frames (index %% %d == 0) evaluated at %dx%d, %d without a pose\n",
              r.frames.size(), r.candidates, args.options.every, r.width, r.height, r.without_pose);
  std::printf("PSNR %.3f dB  SSIM %.4f  LPIPS ", r.psnr, r.ssim);
  if (r.lpips) {
    std::printf("%.4f (%s)\n", *r.lpips, r.lpips_note.c_str());
  } else {
    std::printf("null (%s)\n", r.lpips_note.c_str());
  }
  std::printf("map %.3f MB (10^6 bytes), %d Gaussians\n", size.megabytes(), size.gaussians);
  if (!args.save.empty()) std::printf("wrote %s\n", args.save.c_str());
  return kExitOk;
}

int RunReport(ReportArgs args) {
  if (args.scale) args.options.render.scale = *args.scale;
  args.options.evaluate_renders = !args.no_render;
  const fs::path output =
      args.output.empty() ? fs::path(args.run_dir) / "report" : fs::path(args.output);
  const eval::ReportResult result = eval::WriteReport(args.run_dir, output, args.options);
  const json report = json::parse(io::ReadTextFile(result.json));
  if (args.json) {
    std::printf("%s\n", report["summary"].dump(2).c_str());
    return kExitOk;
  }
  std::printf("%s", eval::FormatResultsTable({report["summary"]}).c_str());
  for (const std::string& note : result.notes) std::printf("note: %s\n", note.c_str());
  std::printf("wrote %s, %s and %s\n", result.html.string().c_str(),
              result.markdown.string().c_str(), result.json.string().c_str());
  return kExitOk;
}

int RunTable(const TableArgs& args) {
  std::vector<json> summaries;
  for (const std::string& run : args.runs) {
    fs::path file = run;
    if (fs::is_directory(file)) file = file / "report" / "report.json";
    if (!fs::exists(file)) {
      throw InputError(file.string(), "no report: run 'mgso eval report " + run + "' first");
    }
    try {
      summaries.push_back(json::parse(io::ReadTextFile(file)).at("summary"));
    } catch (const json::exception& e) {
      throw InputError(file.string(), std::string("not a report.json: ") + e.what());
    }
  }
  if (args.json) {
    std::printf("%s\n", json(summaries).dump(2).c_str());
  } else {
    std::printf("%s", eval::FormatResultsTable(summaries).c_str());
  }
  return kExitOk;
}

void AddTrajectoryOptions(CLI::App* sub, TrajectoryArgs* args) {
  sub->add_option("ground_truth", args->reference,
                  "ground truth: TUM or EuRoC CSV file, or a dataset folder")
      ->required();
  sub->add_option("estimate", args->estimate,
                  "estimated trajectory (TUM, '# segment k' lines allowed)")
      ->required();
  sub->add_option("--align", args->options.alignment, "alignment: sim3 (monocular), se3 or none")
      ->check(CLI::IsMember({"sim3", "se3", "none"}))
      ->capture_default_str();
  sub->add_option("--max-time-diff", args->options.max_time_difference_s,
                  "association tolerance in seconds")
      ->capture_default_str();
  sub->add_flag("--whole", args->whole,
                "one alignment for the whole file instead of one per '# segment'");
  sub->add_flag("--json", args->json, "print the result as JSON");
}

void RegisterEvalSubcommands(CLI::App* eval, std::function<int()>* run) {
  auto ate = std::make_shared<TrajectoryArgs>();
  CLI::App* ate_cmd =
      eval->add_subcommand("ate", "Absolute trajectory error (evo_ape's definition)");
  AddTrajectoryOptions(ate_cmd, ate.get());

  auto rpe = std::make_shared<TrajectoryArgs>();
  CLI::App* rpe_cmd = eval->add_subcommand("rpe", "Relative pose error (evo_rpe's definition)");
  AddTrajectoryOptions(rpe_cmd, rpe.get());
  rpe_cmd->add_option("--delta", rpe->options.rpe_delta, "pair distance")->capture_default_str();
  rpe_cmd->add_option("--delta-unit", rpe->options.rpe_unit, "frames or seconds")
      ->check(CLI::IsMember({"frames", "seconds"}))
      ->capture_default_str();
  rpe_cmd->add_flag("--all-pairs", rpe->options.rpe_all_pairs,
                    "every start pose (default: consecutive pairs, as evo)");

  auto render = std::make_shared<RenderArgs>();
  CLI::App* render_cmd = eval->add_subcommand(
      "render", "Render a 3DGS map at the estimated poses and compare with the input frames");
  render_cmd->add_option("dataset", render->dataset, "dataset folder")->required();
  render_cmd->add_option("--map", render->map, "the 3DGS map (.ply)")->required();
  render_cmd->add_option("--trajectory", render->trajectory,
                         "world_from_cam poses in the map's world (default: the ground truth)");
  render_cmd->add_option("--every", render->options.every, "evaluate frames with index % N == 0")
      ->capture_default_str();
  render_cmd
      ->add_option("--scale", render->options.scale,
                   "the map's image scale 1/n, as mgso train --scale")
      ->capture_default_str();
  render_cmd->add_option("--lpips", render->lpips_weights,
                         "LPIPS weight file (docs/eval.md); without it LPIPS is null");
  render_cmd
      ->add_option("--lpips-input", render->lpips.input,
                   "3dgs (images in [0,1], 3DGS metrics.py) or lpips ([-1,1])")
      ->check(CLI::IsMember({"3dgs", "lpips"}))
      ->capture_default_str();
  render_cmd->add_option("--save", render->save, "write renders/, gt/, compare/ and results.json");
  render_cmd->add_option("--format", render->format, "force the dataset format");
  render_cmd->add_option("--calib", render->calibration, "DSO camera.txt overriding the dataset's");
  render_cmd->add_option("--exposure", render->exposure,
                         "the run's exposure.txt: compare each render at its frame's exposure");
  render_cmd->add_option("--set", render->overrides, "override one option, key=value (repeatable)")
      ->allow_extra_args(false);
  render_cmd->add_flag("--json", render->json, "print the result as JSON");

  auto report = std::make_shared<ReportArgs>();
  CLI::App* report_cmd =
      eval->add_subcommand("report", "HTML and Markdown report of a run folder, with plots");
  report_cmd->add_option("run_dir", report->run_dir, "output folder of mgso run / odometry / train")
      ->required();
  report_cmd->add_option("--output,-o", report->output, "report folder (default RUN_DIR/report)");
  report_cmd->add_option("--dataset", report->options.dataset,
                         "dataset folder (default: metrics.json's \"dataset\")");
  report_cmd->add_option("--lpips", report->options.lpips_weights, "LPIPS weight file");
  report_cmd->add_option("--lpips-input", report->options.lpips.input, "3dgs or lpips")
      ->check(CLI::IsMember({"3dgs", "lpips"}))
      ->capture_default_str();
  report_cmd
      ->add_option("--every", report->options.render.every, "evaluate frames with index % N == 0")
      ->capture_default_str();
  report_cmd->add_option("--scale", report->scale,
                         "the map's image scale (default: config.yaml's scale, else 1)");
  report_cmd->add_option("--examples", report->options.examples, "render comparisons shown")
      ->capture_default_str();
  report_cmd->add_flag("--no-render", report->no_render, "skip rendering the map");
  report_cmd->add_flag("--json", report->json, "print the summary as JSON");

  auto table = std::make_shared<TableArgs>();
  CLI::App* table_cmd =
      eval->add_subcommand("table", "One table of several reported runs (as the paper's)");
  table_cmd->add_option("runs", table->runs, "run folders (with report/) or report.json files")
      ->required();
  table_cmd->add_flag("--json", table->json, "print the summaries as JSON");

  *run = [=] {
    if (ate_cmd->parsed()) return RunAte(*ate);
    if (rpe_cmd->parsed()) return RunRpe(*rpe);
    if (render_cmd->parsed()) return RunRender(*render);
    if (report_cmd->parsed()) return RunReport(*report);
    if (table_cmd->parsed()) return RunTable(*table);
    return kExitUsage;
  };
}

}  // namespace

Command RegisterEvalCommand(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "eval", "Evaluation: ATE/RPE, render quality (PSNR, SSIM, LPIPS), reports, tables");
  sub->require_subcommand(1);
  auto run = std::make_shared<std::function<int()>>();
  RegisterEvalSubcommands(sub, run.get());
  return {sub, [run] { return (*run)(); }};
}

}  // namespace mgso::app
