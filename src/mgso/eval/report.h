#pragma once
// `mgso eval report RUN_DIR`: one self-contained report of a run folder written by `mgso
// run`, `mgso odometry` or `mgso train`, with a section for each thing the folder has:
//
//   metrics.json      the run's own measurements (a table), the dataset path ("dataset")
//   config.yaml       shown as is; its dataset.* keys reopen the dataset as the run did
//   trajectory.txt    ATE / RPE against the dataset's ground truth, trajectory plots (top and
//                     side view) and the translation error over time
//   map.ply           size (bytes, MB = 10⁶ bytes, Gaussians) and, with the dataset, the
//                     render protocol (render_evaluation.h) at the estimated poses (the
//                     ground-truth poses when there is no trajectory, as for `mgso train`),
//                     with the worst, median and best frames beside their input and an
//                     error heat map
//   renders/*.png     the run's own render | input pairs, shown as they are
//
// Output (in `output`, default RUN_DIR/report): report.html (every image embedded, one file
// to send), report.md with the PNG files beside it, and report.json (the summary row that
// `mgso eval table` prints, plus every measurement).

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "mgso/eval/lpips.h"
#include "mgso/eval/render_evaluation.h"
#include "mgso/eval/trajectory_evaluation.h"

namespace mgso::eval {

struct ReportOptions {
  std::string dataset;        // the dataset folder; empty: metrics.json's "dataset"
  std::string lpips_weights;  // an LPIPS weight file; empty: LPIPS is reported as absent
  LpipsOptions lpips;
  TrajectoryEvalOptions trajectory;
  RenderEvalOptions render;  // render.scale 0 (default): config.yaml's top-level 'scale', else 1
  int examples = 3;          // render comparisons shown (worst, median, best PSNR)
  bool evaluate_renders = true;

  ReportOptions() { render.scale = 0.0; }

  template <class V>
  void VisitFields(V&& v) {
    v("dataset", dataset);
    v("lpips_weights", lpips_weights);
    v("examples", examples);
    v("evaluate_renders", evaluate_renders);
    v("lpips", lpips);
    v("trajectory", trajectory);
    v("render", render);
  }
  void Validate() const;
};

struct ReportResult {
  std::filesystem::path html;
  std::filesystem::path markdown;
  std::filesystem::path json;
  std::vector<std::string> notes;  // what could not be evaluated, and why
};

// Throws InputError naming RUN_DIR when it is not a folder or has neither metrics.json,
// trajectory.txt nor map.ply, and for malformed files in it. A dataset that cannot be found
// is a note, not an error (the sections that need it say so).
ReportResult WriteReport(const std::filesystem::path& run_dir, const std::filesystem::path& output,
                         const ReportOptions& options);

// A render evaluation as `mgso eval render --json` and report.json's "render" write it: the
// image size, frames evaluated and without a pose, the means and each frame's PSNR, SSIM and
// LPIPS (null when absent), and lpips_note.
nlohmann::json RenderEvaluationJson(const RenderEvaluation& evaluation);

// "frame 12: PSNR 31.20 dB, SSIM 0.912", the caption of a frame's comparison image.
std::string RenderCaption(const FrameQuality& quality);

// The paper-style table of report.json summaries: one row per run (sequence, PSNR, SSIM,
// LPIPS, ATE RMSE in cm, map MB, Gaussians, fps), a mean row when there are several. Absent
// values are '-'.
std::string FormatResultsTable(const std::vector<nlohmann::json>& summaries);

}  // namespace mgso::eval
