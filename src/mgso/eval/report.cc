#include "mgso/eval/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "mgso/eval/plots.h"
#include "mgso/image/image_io.h"
#include "mgso/io/config.h"
#include "mgso/io/dataset_files.h"
#include "mgso/io/open_dataset.h"
#include "mgso/splat/splat_ply.h"
#include "mgso/util/error.h"
#include "mgso/util/options.h"

namespace mgso::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// A small document model, rendered once as Markdown (images as files beside it) and once as
// HTML (images embedded), so that the two never disagree.

struct Block {
  enum class Kind { kHeading, kText, kTable, kImage, kCode };
  Kind kind = Kind::kText;
  std::string text;                            // heading, text, caption, code
  std::vector<std::vector<std::string>> rows;  // table: the first row is the header
  fs::path image;                              // relative to the report folder
};

class Document {
 public:
  void Heading(const std::string& text) {
    blocks_.push_back({Block::Kind::kHeading, text, {}, {}});
  }
  void Text(const std::string& text) { blocks_.push_back({Block::Kind::kText, text, {}, {}}); }
  void Table(std::vector<std::vector<std::string>> rows) {
    blocks_.push_back({Block::Kind::kTable, "", std::move(rows), {}});
  }
  void Image(const fs::path& file, const std::string& caption) {
    blocks_.push_back({Block::Kind::kImage, caption, {}, file});
  }
  void Code(const std::string& text) { blocks_.push_back({Block::Kind::kCode, text, {}, {}}); }
  void Append(const Document& other) {
    blocks_.insert(blocks_.end(), other.blocks_.begin(), other.blocks_.end());
  }

  std::string Markdown() const;
  std::string Html(const fs::path& folder) const;

 private:
  std::vector<Block> blocks_;
};

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Base64(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::uint32_t v = static_cast<std::uint8_t>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<std::uint8_t>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<std::uint8_t>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

std::string Document::Markdown() const {
  std::ostringstream md;
  for (const Block& b : blocks_) {
    switch (b.kind) {
      case Block::Kind::kHeading:
        md << (&b == &blocks_.front() ? "# " : "## ") << b.text << "\n\n";
        break;
      case Block::Kind::kText:
        md << b.text << "\n\n";
        break;
      case Block::Kind::kTable:
        for (std::size_t r = 0; r < b.rows.size(); ++r) {
          md << "|";
          for (const std::string& cell : b.rows[r]) md << " " << cell << " |";
          md << "\n";
          if (r == 0) {
            md << "|";
            for (std::size_t c = 0; c < b.rows[0].size(); ++c) md << "---|";
            md << "\n";
          }
        }
        md << "\n";
        break;
      case Block::Kind::kImage:
        md << "![" << b.text << "](" << b.image.generic_string() << ")\n\n*" << b.text << "*\n\n";
        break;
      case Block::Kind::kCode:
        md << "```\n" << b.text << (b.text.ends_with("\n") ? "" : "\n") << "```\n\n";
        break;
    }
  }
  return md.str();
}

std::string Document::Html(const fs::path& folder) const {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>"
       << Escape(blocks_.empty() ? "MGSO report" : blocks_.front().text) << "</title>\n"
       << "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}"
          "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px "
          "8px;text-align:right}th{background:#eee}td:first-child{text-align:left}"
          "img{max-width:100%}pre{background:#f4f4f4;padding:1em;overflow:auto}"
          "figcaption{color:#555;font-size:90%}</style></head><body>\n";
  bool first = true;
  for (const Block& b : blocks_) {
    switch (b.kind) {
      case Block::Kind::kHeading:
        html << (first ? "<h1>" : "<h2>") << Escape(b.text) << (first ? "</h1>\n" : "</h2>\n");
        first = false;
        break;
      case Block::Kind::kText:
        html << "<p>" << Escape(b.text) << "</p>\n";
        break;
      case Block::Kind::kTable:
        html << "<table>\n";
        for (std::size_t r = 0; r < b.rows.size(); ++r) {
          html << "<tr>";
          for (const std::string& cell : b.rows[r]) {
            html << (r == 0 ? "<th>" : "<td>") << Escape(cell) << (r == 0 ? "</th>" : "</td>");
          }
          html << "</tr>\n";
        }
        html << "</table>\n";
        break;
      case Block::Kind::kImage: {
        const std::string bytes = io::ReadTextFile(folder / b.image);
        html << "<figure><img alt=\"" << Escape(b.text) << "\" src=\"data:image/png;base64,"
             << Base64(bytes) << "\"><figcaption>" << Escape(b.text) << "</figcaption></figure>\n";
        break;
      }
      case Block::Kind::kCode:
        html << "<pre>" << Escape(b.text) << "</pre>\n";
        break;
    }
  }
  html << "</body></html>\n";
  return html.str();
}

// ---------------------------------------------------------------------------------------------

// v with `decimals` digits after the point.
std::string Fixed(double v, int decimals) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, v);
  return text;
}

// v with `digits` significant digits.
std::string Sig(double v, int digits) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*g", digits, v);
  return text;
}

std::string FormatOptional(const json& j, const char* key, int decimals, double scale = 1) {
  if (!j.contains(key) || !j[key].is_number()) return "-";
  return Fixed(scale * j[key].get<double>(), decimals);
}

// What the run folder holds.
struct RunFolder {
  fs::path dir;
  json metrics;  // empty object when there is no metrics.json
  std::string config;
  std::optional<fs::path> trajectory;
  std::optional<fs::path> map;
  std::optional<fs::path> exposure;  // exposure.txt: the frames' exposure relative to the map
  std::vector<fs::path> renders;
};

RunFolder ScanRunFolder(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir.string(), "not a run folder");
  RunFolder run;
  run.dir = dir;
  run.metrics = json::object();
  if (fs::exists(dir / "metrics.json")) {
    try {
      run.metrics = json::parse(io::ReadTextFile(dir / "metrics.json"));
    } catch (const json::exception& e) {
      throw InputError((dir / "metrics.json").string(), std::string("malformed JSON: ") + e.what());
    }
  }
  if (fs::exists(dir / "config.yaml")) run.config = io::ReadTextFile(dir / "config.yaml");
  if (fs::exists(dir / "trajectory.txt")) run.trajectory = dir / "trajectory.txt";
  if (fs::exists(dir / "map.ply")) run.map = dir / "map.ply";
  if (fs::exists(dir / "exposure.txt")) run.exposure = dir / "exposure.txt";
  if (fs::is_directory(dir / "renders")) {
    for (const fs::directory_entry& e : fs::directory_iterator(dir / "renders")) {
      if (e.path().extension() == ".png") run.renders.push_back(e.path());
    }
    std::sort(run.renders.begin(), run.renders.end());
  }
  if (!fs::exists(dir / "metrics.json") && !run.trajectory && !run.map) {
    throw InputError(dir.string(),
                     "has no metrics.json, trajectory.txt or map.ply: not an mgso run folder");
  }
  return run;
}

// The dataset.* keys of the run's config.yaml (format, calibration, ground truth override),
// so that the dataset opens as it did for the run; unknown keys are ignored.
io::DatasetOptions DatasetOptionsFromConfig(const RunFolder& run) {
  io::DatasetOptions options;
  if (run.config.empty()) return options;
  io::ApplyOptionsYamlSubtree(run.config, "config.yaml", "dataset.", options);
  return options;
}

double ScaleFromConfig(const RunFolder& run) {
  if (run.config.empty()) return 1.0;
  for (const auto& [key, value] :
       io::ReadYamlLeaves(run.config, (run.dir / "config.yaml").string())) {
    if (key == "scale") return options_internal::ParseDouble(value, "config.yaml scale");
  }
  return 1.0;
}

std::optional<fs::path> ResolveDataset(const RunFolder& run, const ReportOptions& options,
                                       std::vector<std::string>* notes) {
  std::string recorded = options.dataset;
  if (recorded.empty() && run.metrics.contains("dataset") && run.metrics["dataset"].is_string()) {
    recorded = run.metrics["dataset"].get<std::string>();
  }
  if (recorded.empty()) {
    notes->push_back(
        "no dataset recorded in metrics.json: pass --dataset DIR for ground truth and renders");
    return std::nullopt;
  }
  for (const fs::path& candidate : {fs::path(recorded), run.dir / recorded}) {
    if (fs::exists(candidate)) return candidate;
  }
  notes->push_back("dataset " + recorded + " not found: pass --dataset DIR");
  return std::nullopt;
}

std::vector<std::string> StatsRow(const std::string& name, const ErrorStatistics& s, int digits) {
  return {name,
          std::to_string(s.count),
          Sig(s.rmse, digits),
          Sig(s.mean, digits),
          Sig(s.median, digits),
          Sig(s.std, digits),
          Sig(s.min, digits),
          Sig(s.max, digits)};
}

json StatsJson(const ErrorStatistics& s) {
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"std", s.std},     {"min", s.min},   {"max", s.max}};
}

void WriteFigure(const fs::path& folder, const std::string& name, const ImageRgb8& image,
                 const std::string& caption, Document* doc) {
  WriteImage(folder / name, image);
  doc->Image(name, caption);
}

// ---------------------------------------------------------------------------------------------

void TrajectorySection(const TrajectoryEvaluation& e, const fs::path& folder, Document* doc,
                       json* report) {
  doc->Heading("Trajectory");
  char text[512];
  std::snprintf(text, sizeof(text),
                "%d of %d estimated poses associated with the ground truth; alignment %s "
                "(Umeyama, per segment: each has its own scale); ground-truth path %.3f m; ATE "
                "RMSE %.4g m = %.3g %% of the path.",
                e.num_associated, e.num_estimated, e.alignment.c_str(), e.path_length, e.ate.rmse,
                e.path_length > 0 ? 100.0 * e.ate.rmse / e.path_length : 0.0);
  doc->Text(text);
  doc->Table({{"error", "n", "RMSE", "mean", "median", "std", "min", "max"},
              StatsRow("ATE [m]", e.ate, 5),
              StatsRow("RPE translation [m]", e.rpe_translation, 5),
              StatsRow("RPE rotation [deg]", e.rpe_rotation_deg, 4)});
  if (e.segments.size() > 1 || !e.skipped_segments.empty()) {
    std::vector<std::vector<std::string>> rows = {
        {"segment", "poses", "associated", "scale", "ATE RMSE [m]"}};
    json segments = json::array();
    for (const SegmentEvaluation& s : e.segments) {
      rows.push_back({std::to_string(s.segment), std::to_string(s.num_estimated),
                      std::to_string(s.ate.num_poses), Sig(s.ate.alignment.scale(), 5),
                      Sig(s.ate.rmse, 5)});
      segments.push_back({{"segment", s.segment},
                          {"poses", s.num_estimated},
                          {"associated", s.ate.num_poses},
                          {"scale", s.ate.alignment.scale()},
                          {"ate_rmse_m", s.ate.rmse}});
    }
    for (int id : e.skipped_segments)
      rows.push_back({std::to_string(id), "-", "-", "-", "skipped"});
    doc->Table(rows);
    (*report)["trajectory"]["segments"] = segments;
  }
  WriteFigure(folder, "trajectory_top.png", PlotTrajectoryView(e, true),
              "Estimated trajectory (aligned) and ground truth, top view", doc);
  WriteFigure(folder, "trajectory_side.png", PlotTrajectoryView(e, false),
              "Estimated trajectory (aligned) and ground truth, side view", doc);
  WriteFigure(folder, "translation_error.png", PlotTranslationError(e),
              "Translation error (ATE) over time", doc);
  json& t = (*report)["trajectory"];
  t["alignment"] = e.alignment;
  t["estimated_poses"] = e.num_estimated;
  t["associated_poses"] = e.num_associated;
  t["skipped_segments"] = e.skipped_segments;
  t["path_length_m"] = e.path_length;
  t["ate_m"] = StatsJson(e.ate);
  t["rpe_translation_m"] = StatsJson(e.rpe_translation);
  t["rpe_rotation_deg"] = StatsJson(e.rpe_rotation_deg);
}

// The worst, median and best frames by PSNR (as many as asked, evenly spread in that order).
std::vector<int> ExampleFrames(const RenderEvaluation& r, int count) {
  std::vector<const FrameQuality*> sorted;
  for (const FrameQuality& f : r.frames) sorted.push_back(&f);
  std::sort(sorted.begin(), sorted.end(),
            [](const FrameQuality* a, const FrameQuality* b) { return a->psnr < b->psnr; });
  std::vector<int> picks;
  const int n = static_cast<int>(sorted.size());
  for (int k = 0; k < std::min(count, n); ++k) {
    const int at = count == 1 ? 0 : static_cast<int>(std::lround(k * (n - 1.0) / (count - 1.0)));
    if (std::find(picks.begin(), picks.end(), sorted[at]->index) == picks.end()) {
      picks.push_back(sorted[at]->index);
    }
  }
  return picks;
}

void RenderSection(io::Dataset& dataset, const splat::Gaussians& map,
                   const SegmentedTrajectory& poses, const std::string& poses_name,
                   const std::vector<FrameExposure>* exposures, const ReportOptions& options,
                   const fs::path& folder, Document* doc, json* report) {
  std::unique_ptr<Lpips> lpips;
  if (!options.lpips_weights.empty()) {
    lpips = std::make_unique<Lpips>(Lpips::Load(options.lpips_weights, options.lpips));
  }
  spdlog::info("report: rendering the frames with index % {} == 0 at the {} poses",
               options.render.every, poses_name);
  const RenderEvaluation r =
      EvaluateRenders(dataset, map, poses, options.render, lpips.get(), {}, exposures);
  doc->Heading("Rendering");
  char text[512];
  std::snprintf(text, sizeof(text),
                "The map rendered at the %s poses of the frames with index %% %d == 0 and "
                "compared with the undistorted input frame at %dx%d: %zu frames evaluated, %d "
                "without a pose skipped. LPIPS: %s.",
                poses_name.c_str(), options.render.every, r.width, r.height, r.frames.size(),
                r.without_pose, r.lpips_note.c_str());
  doc->Text(text);
  doc->Table({{"PSNR [dB]", "SSIM", "LPIPS", "frames"},
              {Fixed(r.psnr, 2), Fixed(r.ssim, 4), r.lpips ? Fixed(*r.lpips, 4) : "-",
               std::to_string(r.frames.size())}});
  PlotSeries psnr{"PSNR", {}, {}, {31, 119, 180}, 2, false};
  for (const FrameQuality& f : r.frames) {
    psnr.x.push_back(f.index);
    psnr.y.push_back(f.psnr);
  }
  PlotOptions plot;
  plot.title = "PSNR per evaluated frame";
  plot.x_label = "frame";
  plot.y_label = "PSNR [dB]";
  WriteFigure(folder, "psnr.png", LinePlot({psnr}, plot), "PSNR of each evaluated frame", doc);
  for (int index : ExampleFrames(r, options.examples)) {
    RenderEvalOptions one = options.render;
    one.first_frame = index;
    one.last_frame = index + 1;
    one.every = 1;
    EvaluateRenders(
        dataset, map, poses, one, nullptr,
        [&](const FrameQuality& q, const ImageRgb8& render, const ImageRgb8& input) {
          const std::string caption = RenderCaption(q);
          char name[64];
          std::snprintf(name, sizeof(name), "render_%06d.png", q.index);
          WriteFigure(folder, name, RenderComparison(input, render, caption), caption, doc);
        },
        exposures);
  }
  json render = RenderEvaluationJson(r);
  render["poses"] = poses_name;
  render["every"] = options.render.every;
  render["scale"] = options.render.scale;
  (*report)["render"] = std::move(render);
}

void MapSection(const MapSize& size, Document* doc, json* report) {
  doc->Heading("Map");
  doc->Table(
      {{"file", "bytes", "MB (10^6 bytes)", "Gaussians", "bytes per Gaussian"},
       {"map.ply", std::to_string(size.bytes), Fixed(size.megabytes(), 3),
        std::to_string(size.gaussians),
        size.gaussians > 0 ? Fixed(static_cast<double>(size.bytes) / size.gaussians, 1) : "-"}});
  (*report)["map"] = {
      {"bytes", size.bytes}, {"mb", size.megabytes()}, {"gaussians", size.gaussians}};
}

void RunMetricsSection(const RunFolder& run, Document* doc) {
  if (run.metrics.empty()) return;
  doc->Heading("Run metrics (metrics.json)");
  std::vector<std::vector<std::string>> rows = {{"key", "value"}};
  for (const auto& [key, value] : run.metrics.items()) {
    if (value.is_primitive())
      rows.push_back({key, value.is_string() ? value.get<std::string>() : value.dump()});
  }
  doc->Table(rows);
}

// The summary row: the report's own measurements where it made them, else the run's.
json Summary(const RunFolder& run, const json& report, const std::optional<fs::path>& dataset) {
  const json& m = run.metrics;
  json s;
  s["sequence"] = io::SequenceName(dataset ? *dataset : run.dir);
  s["run_dir"] = run.dir.string();
  s["dataset"] = dataset ? json(dataset->string()) : json(nullptr);
  // The first of `keys` that metrics.json has as a number.
  auto run_number = [&](std::initializer_list<const char*> keys) -> json {
    for (const char* k : keys) {
      if (m.contains(k) && m[k].is_number()) return m[k];
    }
    return nullptr;
  };
  // The report's measurement report[section][key] if it made it, else the run's.
  auto pick = [&](const char* section, const char* key,
                  std::initializer_list<const char*> run_keys) -> json {
    if (report.contains(section) && report[section].contains(key)) return report[section][key];
    return run_number(run_keys);
  };
  const bool rendered = report.contains("render");
  s["psnr_db"] = pick("render", "psnr_db", {"psnr_db", "psnr"});
  s["ssim"] = pick("render", "ssim", {"ssim"});
  s["lpips"] = pick("render", "lpips", {"lpips"});
  s["lpips_note"] = rendered ? report["render"]["lpips_note"] : json("no render evaluation");
  s["quality_source"] = rendered                   ? "eval render protocol"
                        : s["psnr_db"].is_number() ? "the run's metrics.json"
                                                   : "none";
  s["ate_rmse_m"] = report.contains("trajectory") ? report["trajectory"]["ate_m"]["rmse"]
                                                  : run_number({"ate_rmse_m"});
  s["map_bytes"] = pick("map", "bytes", {"map_bytes"});
  s["map_mb"] =
      s["map_bytes"].is_number() ? json(s["map_bytes"].get<double>() / 1e6) : json(nullptr);
  s["gaussians"] = pick("map", "gaussians", {"num_gaussians", "gaussians"});
  if (m.contains("tracking_fps") && m["tracking_fps"].is_number()) {
    s["fps"] = m["tracking_fps"];
  } else if (m.contains("mean_ms_per_frame") && m["mean_ms_per_frame"].is_number() &&
             m["mean_ms_per_frame"].get<double>() > 0) {
    s["fps"] = 1000.0 / m["mean_ms_per_frame"].get<double>();
  } else {
    s["fps"] = nullptr;
  }
  return s;
}

void SummarySection(const json& s, Document* doc) {
  doc->Table({{"PSNR [dB]", "SSIM", "LPIPS", "ATE RMSE [cm]", "map [MB]", "Gaussians", "fps"},
              {FormatOptional(s, "psnr_db", 2), FormatOptional(s, "ssim", 3),
               FormatOptional(s, "lpips", 3), FormatOptional(s, "ate_rmse_m", 3, 100.0),
               FormatOptional(s, "map_mb", 2), FormatOptional(s, "gaussians", 0),
               FormatOptional(s, "fps", 1)}});
  doc->Text("MB = 10^6 bytes of map.ply. Image quality: " + s["quality_source"].get<std::string>() +
            "; LPIPS: " + s["lpips_note"].get<std::string>() + ".");
}

}  // namespace

void ReportOptions::Validate() const {
  lpips.Validate();
  trajectory.Validate();
  RenderEvalOptions r = render;
  if (r.scale == 0.0) r.scale = 1.0;  // 0: from config.yaml
  r.Validate();
  Require(examples >= 0, "report.examples", "must be non-negative");
}

ReportResult WriteReport(const fs::path& run_dir, const fs::path& output,
                         const ReportOptions& options) {
  options.Validate();
  const RunFolder run = ScanRunFolder(run_dir);
  fs::create_directories(output);
  ReportResult result;
  json report;
  Document body;
  const std::optional<fs::path> dataset_path = ResolveDataset(run, options, &result.notes);
  std::unique_ptr<io::Dataset> dataset;
  if (dataset_path) dataset = io::OpenDataset(*dataset_path, DatasetOptionsFromConfig(run));

  std::optional<SegmentedTrajectory> trajectory;
  if (run.trajectory) trajectory = io::ReadSegmentedTrajectory(*run.trajectory);
  if (trajectory && dataset) {
    if (dataset->ground_truth().empty()) {
      result.notes.push_back("the dataset has no ground truth: no ATE / RPE");
    } else {
      TrajectorySection(EvaluateTrajectory(*trajectory, dataset->ground_truth(),
                                           dataset->info().ground_truth_source, options.trajectory),
                        output, &body, &report);
    }
  } else if (trajectory) {
    result.notes.push_back("no dataset: no ATE / RPE");
  }

  if (run.map) {
    MapSection(ReadMapSize(*run.map), &body, &report);
    if (dataset && options.evaluate_renders) {
      ReportOptions render_options = options;
      if (render_options.render.scale == 0.0) render_options.render.scale = ScaleFromConfig(run);
      SegmentedTrajectory poses;
      std::string poses_name = "estimated";
      if (trajectory) {
        poses = *trajectory;
      } else {
        poses = {dataset->info().ground_truth_source, {{0, dataset->ground_truth()}}};
        poses_name = "ground-truth";
      }
      if (poses.size() == 0) {
        result.notes.push_back("no poses to render the map at (no trajectory, no ground truth)");
      } else {
        const splat::Gaussians map = splat::ReadSplatPly(*run.map);
        // The frames' exposures go with the run's own poses, not with the ground truth.
        std::vector<FrameExposure> exposures;
        if (trajectory && run.exposure) exposures = ReadExposures(*run.exposure);
        RenderSection(*dataset, map, poses, poses_name, exposures.empty() ? nullptr : &exposures,
                      render_options, output, &body, &report);
      }
    }
  }
  for (const fs::path& png : run.renders) {
    if (&png == &run.renders.front()) body.Heading("Renders written by the run (renders/)");
    fs::copy_file(png, output / ("run_" + png.filename().string()),
                  fs::copy_options::overwrite_existing);
    body.Image("run_" + png.filename().string(), png.filename().string());
  }
  RunMetricsSection(run, &body);
  if (!run.config.empty()) {
    body.Heading("Configuration (config.yaml)");
    body.Code(run.config);
  }

  const json summary = Summary(run, report, dataset_path);
  Document doc;
  doc.Heading("MGSO report: " + summary["sequence"].get<std::string>());
  doc.Text("Run folder " + run.dir.string() +
           (dataset_path ? ", dataset " + dataset_path->string() : std::string(", no dataset")) +
           ".");
  SummarySection(summary, &doc);
  for (const std::string& note : result.notes) doc.Text("Note: " + note + ".");
  doc.Append(body);
  const std::string markdown = doc.Markdown();
  const std::string html = doc.Html(output);

  report["summary"] = summary;
  report["notes"] = result.notes;
  report["run_metrics"] = run.metrics;
  result.markdown = output / "report.md";
  result.html = output / "report.html";
  result.json = output / "report.json";
  io::WriteTextFileAtomic(result.markdown, markdown);
  io::WriteTextFileAtomic(result.html, html);
  io::WriteTextFileAtomic(result.json, report.dump(2) + "\n");
  return result;
}

json RenderEvaluationJson(const RenderEvaluation& evaluation) {
  const auto lpips = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  json frames = json::array();
  for (const FrameQuality& f : evaluation.frames) {
    frames.push_back({{"index", f.index},
                      {"timestamp", f.timestamp},
                      {"psnr_db", f.psnr},
                      {"ssim", f.ssim},
                      {"lpips", lpips(f.lpips)}});
  }
  return {{"width", evaluation.width},
          {"height", evaluation.height},
          {"frames_evaluated", evaluation.frames.size()},
          {"frames_without_pose", evaluation.without_pose},
          {"psnr_db", evaluation.psnr},
          {"ssim", evaluation.ssim},
          {"lpips", lpips(evaluation.lpips)},
          {"lpips_note", evaluation.lpips_note},
          {"frames", std::move(frames)}};
}

std::string RenderCaption(const FrameQuality& quality) {
  char caption[128];
  std::snprintf(caption, sizeof(caption), "frame %d: PSNR %.2f dB, SSIM %.3f", quality.index,
                quality.psnr, quality.ssim);
  return caption;
}

std::string FormatResultsTable(const std::vector<json>& summaries) {
  struct Column {
    const char* title;
    const char* key;
    int decimals;
    double scale;
  };
  const Column columns[] = {{"PSNR [dB]", "psnr_db", 2, 1.0},
                            {"SSIM", "ssim", 3, 1.0},
                            {"LPIPS", "lpips", 3, 1.0},
                            {"ATE RMSE [cm]", "ate_rmse_m", 3, 100.0},
                            {"map [MB]", "map_mb", 2, 1.0},
                            {"Gaussians", "gaussians", 0, 1.0},
                            {"fps", "fps", 1, 1.0}};
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"sequence"});
  for (const Column& c : columns) rows[0].push_back(c.title);
  for (const json& s : summaries) {
    std::vector<std::string> row = {s.value("sequence", std::string("?"))};
    for (const Column& c : columns) row.push_back(FormatOptional(s, c.key, c.decimals, c.scale));
    rows.push_back(row);
  }
  if (summaries.size() > 1) {
    std::vector<std::string> mean = {"mean"};
    for (const Column& c : columns) {
      double sum = 0.0;
      int n = 0;
      for (const json& s : summaries) {
        if (s.contains(c.key) && s[c.key].is_number()) {
          sum += s[c.key].get<double>();
          ++n;
        }
      }
      mean.push_back(n == static_cast<int>(summaries.size()) ? Fixed(c.scale * sum / n, c.decimals)
                                                             : "-");
    }
    rows.push_back(mean);
  }
  std::vector<std::size_t> widths(rows[0].size(), 0);
  for (const auto& row : rows)
    for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
  std::ostringstream out;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    out << "|";
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      const std::string& cell = rows[r][c];
      const std::string pad(widths[c] - cell.size(), ' ');
      out << " " << (c == 0 ? cell + pad : pad + cell) << " |";
    }
    out << "\n";
    if (r == 0) {
      out << "|";
      for (std::size_t w : widths) out << std::string(w + 2, '-') << "|";
      out << "\n";
    }
  }
  return out.str();
}

}  // namespace mgso::eval
