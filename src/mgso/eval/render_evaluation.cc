#include "mgso/eval/render_evaluation.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "mgso/camera/undistorter.h"
#include "mgso/eval/image_metrics.h"
#include "mgso/util/error.h"
#include "mgso/util/file_read.h"
#include "mgso/util/options.h"

namespace mgso::eval {
namespace {

// The `member` of the item (sorted by timestamp) nearest t within `tolerance`.
template <class Item, class Value>
std::optional<Value> NearestWithin(const std::vector<Item>& items, double t, double tolerance,
                                   Value Item::*member) {
  const auto it = std::lower_bound(items.begin(), items.end(), t,
                                   [](const Item& item, double v) { return item.timestamp < v; });
  std::optional<Value> best;
  double best_dt = tolerance;
  for (auto c : {it, it == items.begin() ? items.end() : it - 1}) {
    if (c == items.end()) continue;
    const double dt = std::abs(c->timestamp - t);
    if (dt <= best_dt) {
      best_dt = dt;
      best = (*c).*member;
    }
  }
  return best;
}

// The estimated pose nearest in time to t within tolerance; poses sorted by time.
std::optional<SE3d> PoseAt(const std::vector<io::TimedPose>& poses, double t, double tolerance) {
  return NearestWithin(poses, t, tolerance, &io::TimedPose::world_from_cam);
}

splat::ColourAffine ExposureAt(const std::vector<FrameExposure>& exposures, double t,
                               double tolerance) {
  return NearestWithin(exposures, t, tolerance, &FrameExposure::exposure)
      .value_or(splat::ColourAffine{});
}

void Summarize(const Lpips* lpips, RenderEvaluation* result) {
  const double n = static_cast<double>(result->frames.size());
  double lpips_sum = 0.0;
  for (const FrameQuality& f : result->frames) {
    result->psnr += f.psnr / n;
    result->ssim += f.ssim / n;
    if (f.lpips) lpips_sum += *f.lpips;
  }
  if (lpips != nullptr) {
    result->lpips = lpips_sum / n;
    result->lpips_note = lpips->Description();
  } else {
    result->lpips_note = "no LPIPS weights given (--lpips FILE; docs/eval.md)";
  }
}

}  // namespace

void RenderEvalOptions::Validate() const {
  Require(every >= 1, "render_eval.every", "must be at least 1");
  const double inverse = 1.0 / scale;
  Require(scale > 0.0 && scale <= 1.0 && std::abs(inverse - std::round(inverse)) < 1e-6,
          "render_eval.scale", "must be 1/n for an integer n (1, 0.5, 0.25, ...)");
  Require(max_time_difference_s >= 0.0 && std::isfinite(max_time_difference_s),
          "render_eval.max_time_difference_s", "must be a non-negative number of seconds");
  Require(first_frame >= 0, "render_eval.first_frame", "must be non-negative");
  Require(last_frame == -1 || last_frame > first_frame, "render_eval.last_frame",
          "must be -1 or after first_frame");
  render.Validate();
}

int RenderEvalOptions::factor() const { return static_cast<int>(std::lround(1.0 / scale)); }

ImageRgb8 BoxDownscale(const ImageRgb8& image, int factor) {
  if (factor == 1) return image;
  const int w = image.width() / factor;
  const int h = image.height() / factor;
  ImageRgb8 out(w, h);
  const int area = factor * factor;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        int sum = 0;
        for (int dy = 0; dy < factor; ++dy) {
          for (int dx = 0; dx < factor; ++dx) sum += image(factor * x + dx, factor * y + dy, c);
        }
        out(x, y, c) = static_cast<std::uint8_t>((sum + area / 2) / area);
      }
    }
  }
  return out;
}

PinholeCamera BoxDownscaleCamera(const PinholeCamera& camera, int factor) {
  PinholeCamera out = camera;
  out.width = camera.width / factor;
  out.height = camera.height / factor;
  out.fx = camera.fx / factor;
  out.fy = camera.fy / factor;
  out.cx = (camera.cx + 0.5) / factor - 0.5;
  out.cy = (camera.cy + 0.5) / factor - 0.5;
  return out;
}

ImageRgb8 QuantizeRender(const splat::RenderOutput& output, splat::ColourAffine exposure) {
  ImageRgb8 image(output.width, output.height);
  for (std::size_t k = 0; k < output.color.size(); ++k) {
    image.data()[k] = static_cast<std::uint8_t>(
        std::lround(255.0f * std::clamp(exposure.Apply(output.color[k]), 0.0f, 1.0f)));
  }
  return image;
}

RenderEvaluation EvaluateRenders(io::Dataset& dataset, const splat::Gaussians& map,
                                 const SegmentedTrajectory& trajectory,
                                 const RenderEvalOptions& options, const Lpips* lpips,
                                 const RenderFrameCallback& on_frame,
                                 const std::vector<FrameExposure>* exposures) {
  options.Validate();
  const io::SequenceInfo& info = dataset.info();
  const Undistorter undistorter(
      info.calibration.input, info.calibration.output, {},
      info.calibration_source.empty() ? info.path.string() : info.calibration_source);
  const int factor = options.factor();
  splat::View view;
  view.camera = BoxDownscaleCamera(undistorter.output(), factor);
  splat::RenderOptions render_options = options.render;
  render_options.raster.render_depth = false;  // colour only
  splat::Renderer renderer(render_options);
  const std::vector<io::TimedPose> poses = trajectory.AllPoses();

  RenderEvaluation result;
  result.width = view.camera.width;
  result.height = view.camera.height;
  result.num_gaussians = map.size();
  const int size = dataset.size().value_or(0);
  const int end = options.last_frame < 0 ? size : std::min(size, options.last_frame);
  for (int i = options.first_frame; i < end; ++i) {
    if (i % options.every != 0) continue;
    ++result.candidates;
    // Peek first, so that frames without a pose are never decoded.
    std::optional<io::Frame> frame;
    double t = 0.0;
    if (const std::optional<io::FrameMetadata> meta = dataset.PeekFrame(i)) {
      t = meta->timestamp;
    } else {
      frame = dataset.ReadFrame(i);
      t = frame->timestamp;
    }
    const std::optional<SE3d> world_from_cam = PoseAt(poses, t, options.max_time_difference_s);
    if (!world_from_cam) {
      ++result.without_pose;
      continue;
    }
    if (!frame) frame = dataset.ReadFrame(i);
    const ImageRgb8 reference = BoxDownscale(undistorter.Undistort(frame->rgb), factor);
    view.cam_from_world = world_from_cam->Inverse();
    const ImageRgb8 render = QuantizeRender(
        renderer.Render(map, view), exposures == nullptr
                                        ? splat::ColourAffine{}
                                        : ExposureAt(*exposures, t, options.max_time_difference_s));
    FrameQuality quality{i, t, frame->source, 0.0, 0.0, std::nullopt};
    const std::string render_name = "render of frame " + std::to_string(i);
    quality.psnr = Psnr(render, reference, render_name, frame->source);
    quality.ssim = Ssim(render, reference, render_name, frame->source);
    if (lpips != nullptr)
      quality.lpips = lpips->Distance(render, reference, render_name, frame->source);
    if (on_frame) on_frame(quality, render, reference);
    result.frames.push_back(std::move(quality));
  }
  if (result.frames.empty()) {
    throw InputError(trajectory.source,
                     "none of the " + std::to_string(result.candidates) + " frames of " +
                         info.path.string() + " with index % " + std::to_string(options.every) +
                         " == 0 has an estimated pose within " +
                         std::to_string(options.max_time_difference_s) +
                         " s of its timestamp: is this the trajectory of that dataset?");
  }
  Summarize(lpips, &result);
  return result;
}

MapSize ReadMapSize(const std::filesystem::path& map_ply) {
  MapSize size;
  size.bytes = CheckReadableFile(map_ply, MaxInMemoryFileBytes());
  std::ifstream in(map_ply, std::ios::binary);
  if (!in) throw InputError(map_ply.string(), "cannot open the map");
  std::string line;
  for (int n = 0; n < 200 && std::getline(in, line); ++n) {
    if (line.rfind("end_header", 0) == 0) break;
    std::istringstream words(line);
    std::string element;
    std::string name;
    long long count = -1;
    if (words >> element >> name >> count && element == "element" && name == "vertex" &&
        count >= 0) {
      size.gaussians = static_cast<int>(count);
      return size;
    }
  }
  throw InputError(map_ply.string(), "not a PLY file with an 'element vertex N' header line");
}

}  // namespace mgso::eval
