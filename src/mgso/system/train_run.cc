#include "mgso/system/train_run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>

#include <spdlog/spdlog.h>

#include "mgso/camera/undistorter.h"
#include "mgso/eval/render_evaluation.h"
#include "mgso/io/open_dataset.h"
#include "mgso/io/point_cloud_ply.h"
#include "mgso/splat/image_loss.h"
#include "mgso/splat/splat_ply.h"
#include "mgso/util/error.h"
#include "mgso/util/file_read.h"
#include "mgso/util/options.h"
#include "mgso/util/random.h"

namespace mgso::system {
namespace {

int ScaleFactor(double scale) { return static_cast<int>(std::lround(1.0 / scale)); }

// The training set: every posed frame, undistorted and scaled, split into train / test.
struct PosedImages {
  std::vector<PosedImage> train;
  std::vector<PosedImage> test;
  std::vector<int> train_dataset_index;  // dataset frame of each training image
};

}  // namespace

void RequireFramesFitInMemory(long long frames, int width, int height,
                              std::uintmax_t physical_bytes, const std::string& dataset) {
  constexpr double kBytesPerPixel = 3.0 + 3.0 * sizeof(float);
  const double needed =
      kBytesPerPixel * static_cast<double>(width) * height * std::max(0LL, frames);
  if (physical_bytes == 0 || needed <= 0.5 * static_cast<double>(physical_bytes)) return;
  char text[256];
  std::snprintf(text, sizeof(text),
                "%lld frames of %dx%d need about %.1f GB of memory to train on (%.0f bytes a "
                "pixel), more than half of this machine's %.1f GB; train on fewer frames "
                "(frame_step, last_frame) or at a smaller --scale",
                frames, width, height, needed / 1e9, kBytesPerPixel,
                static_cast<double>(physical_bytes) / 1e9);
  throw InputError(dataset, text);
}

namespace {

PosedImages LoadPosedImages(io::Dataset& dataset, const TrainConfig& config,
                            const Undistorter& undistorter) {
  PosedImages images;
  io::RequireFirstFrameInside(dataset, config.first_frame, "first_frame");
  const int size = dataset.size().value_or(0);
  const int end = config.last_frame < 0 ? size : std::min(size, config.last_frame);
  const int factor = ScaleFactor(config.scale);
  const PinholeCamera camera = DownscaleCamera(undistorter.output(), factor);
  // Below the SSIM window the loss has nothing to compare (it failed an internal check).
  constexpr int kMinTrainPixels = 11;
  Require(camera.width >= kMinTrainPixels && camera.height >= kMinTrainPixels, "scale",
          "1/" + std::to_string(factor) + " makes the " +
              std::to_string(undistorter.output().width) + "x" +
              std::to_string(undistorter.output().height) + " images " +
              std::to_string(camera.width) + "x" + std::to_string(camera.height) +
              "; training needs at least " + std::to_string(kMinTrainPixels) + " pixels a side");
  RequireFramesFitInMemory((end - config.first_frame + config.frame_step - 1) / config.frame_step,
                           camera.width, camera.height, PhysicalMemoryBytes(),
                           dataset.info().path.string());
  int unposed = 0;
  for (int i = config.first_frame; i < end; i += config.frame_step) {
    io::Frame frame = dataset.ReadFrame(i);
    if (!frame.world_from_cam) {
      ++unposed;
      continue;
    }
    PosedImage image;
    image.index = frame.index;
    image.timestamp = frame.timestamp;
    image.view.camera = camera;
    image.view.cam_from_world = frame.world_from_cam->Inverse();
    image.rgb = DownscaleRgb(undistorter.Undistort(frame.rgb), factor);
    image.exposure_ms = frame.exposure_ms;
    const bool held_out = config.eval_every > 0 && frame.index % config.eval_every == 0;
    if (held_out) {
      images.test.push_back(std::move(image));
    } else {
      images.train.push_back(std::move(image));
      images.train_dataset_index.push_back(i);
    }
  }
  if (unposed > 0) spdlog::warn("train: {} frames without a ground-truth pose skipped", unposed);
  if (images.train.empty()) {
    throw InputError(dataset.info().path.string(),
                     "no training frames with a ground-truth pose (training needs posed frames)");
  }
  return images;
}

std::vector<float> ToFloat(const ImageRgb8& image) {
  std::vector<float> out(image.num_values());
  for (std::size_t k = 0; k < out.size(); ++k)
    out[k] = static_cast<float>(image.data()[k]) / 255.0f;
  return out;
}

// Back-projects random pixels with valid depth of init_views training frames, coloured by
// the undistorted image. Depth images are in the input camera's geometry; the undistorter
// maps each output pixel to the input pixel it samples (same optical centre and axes, so the
// z of a point is the same in both).
splat::Gaussians InitializeFromDepth(io::Dataset& dataset, const TrainConfig& config,
                                     const Undistorter& undistorter, const PosedImages& images) {
  const PinholeCamera& camera = undistorter.output();
  const int num_train = static_cast<int>(images.train.size());
  const int views = std::min(config.init_views, num_train);
  const int per_view = (config.init_points + views - 1) / views;
  SplitMix64 rng(config.seed ^ 0x243f6a8885a308d3ULL);
  std::vector<Vec3f> positions;
  std::vector<Vec3f> colors;
  for (int v = 0; v < views; ++v) {
    const int k = static_cast<int>((static_cast<long>(v) * num_train) / views);
    const int index = images.train_dataset_index[k];
    const std::optional<ImageF> depth = dataset.ReadDepth(index);
    if (!depth) {
      throw InputError(dataset.info().path.string(),
                       "frame " + std::to_string(index) +
                           " has no depth image: use --init random or --init FILE.ply");
    }
    const io::Frame frame = dataset.ReadFrame(index);
    const ImageRgb8 rgb = undistorter.Undistort(frame.rgb);
    const SE3d world_from_cam = *frame.world_from_cam;
    // The map holds the reference exposure's colours (SetExposureGains): c / gain.
    const float to_reference =
        1.0f / (255.0f * images.train[static_cast<std::size_t>(k)].exposure.gain);
    int added = 0;
    for (int attempt = 0; attempt < 20 * per_view && added < per_view; ++attempt) {
      const int x = static_cast<int>(rng.Below(static_cast<std::uint64_t>(camera.width)));
      const int y = static_cast<int>(rng.Below(static_cast<std::uint64_t>(camera.height)));
      Vec2d input;
      if (!undistorter.InputPixel(Vec2d(x, y), &input)) continue;
      const int ix = static_cast<int>(std::lround(input.x()));
      const int iy = static_cast<int>(std::lround(input.y()));
      if (!depth->InBounds(ix, iy)) continue;
      const float z = (*depth)(ix, iy);
      if (!(z > 0.0f) || !std::isfinite(z)) continue;
      positions.push_back(
          (world_from_cam * camera.Unproject(Vec2d(x, y), double{z})).cast<float>());
      colors.emplace_back(rgb(x, y, 0) * to_reference, rgb(x, y, 1) * to_reference,
                          rgb(x, y, 2) * to_reference);
      ++added;
    }
  }
  if (positions.empty()) {
    throw InputError(dataset.info().path.string(), "the depth images hold no valid depth");
  }
  return splat::GaussiansFromPoints(positions, colors, config.gaussians);
}

// Uniform points in the box of the camera centres grown by the scene extent, random colours.
splat::Gaussians InitializeRandom(const TrainConfig& config, const PosedImages& images,
                                  float extent) {
  Vec3d lo = Vec3d::Constant(1e30);
  Vec3d hi = Vec3d::Constant(-1e30);
  for (const PosedImage& image : images.train) {
    const Vec3d c = image.view.cam_from_world.Inverse().translation();
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  lo.array() -= extent;
  hi.array() += extent;
  SplitMix64 rng(config.seed ^ 0x13198a2e03707344ULL);
  auto uniform = [&] { return rng.Uniform(); };
  std::vector<Vec3f> positions;
  std::vector<Vec3f> colors;
  for (int i = 0; i < config.init_points; ++i) {
    Vec3d p;
    for (int d = 0; d < 3; ++d) p[d] = lo[d] + (hi[d] - lo[d]) * uniform();
    positions.push_back(p.cast<float>());
    colors.push_back(Vec3d(uniform(), uniform(), uniform()).cast<float>());
  }
  return splat::GaussiansFromPoints(positions, colors, config.gaussians);
}

// A 3DGS map (has f_dc_0) loads as is; any other PLY is a point cloud to initialize from.
splat::Gaussians InitializeFromPly(const std::filesystem::path& path, const TrainConfig& config) {
  CheckReadableFile(path, MaxInMemoryFileBytes());  // a folder or device named x.ply
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "cannot open the initialization file");
  std::string header(4096, '\0');
  in.read(header.data(), static_cast<std::streamsize>(header.size()));
  header.resize(static_cast<std::size_t>(in.gcount()));
  if (header.find("property float f_dc_0") != std::string::npos ||
      header.find("property double f_dc_0") != std::string::npos) {
    return splat::ReadSplatPly(path);
  }
  const std::vector<io::CloudPoint> cloud = io::ReadPointCloudPly(path);
  if (cloud.empty()) throw InputError(path.string(), "the point cloud is empty");
  std::vector<Vec3f> positions;
  std::vector<Vec3f> colors;
  for (const io::CloudPoint& p : cloud) {
    positions.push_back(p.position);
    colors.emplace_back(p.rgb[0] / 255.0f, p.rgb[1] / 255.0f, p.rgb[2] / 255.0f);
  }
  return splat::GaussiansFromPoints(positions, colors, config.gaussians);
}

// Views popped from a shuffled stack, refilled when empty (3DGS's camera order).
class ViewSchedule {
 public:
  ViewSchedule(int count, std::uint64_t seed) : count_(count), rng_(seed) {}
  int Next() {
    if (stack_.empty()) {
      stack_.resize(static_cast<std::size_t>(count_));
      std::iota(stack_.begin(), stack_.end(), 0);
      for (int i = count_ - 1; i > 0; --i) {
        std::swap(stack_[static_cast<std::size_t>(i)],
                  stack_[rng_.Below(static_cast<std::uint64_t>(i) + 1)]);
      }
    }
    const int view = stack_.back();
    stack_.pop_back();
    return view;
  }

 private:
  int count_;
  SplitMix64 rng_;
  std::vector<int> stack_;
};

std::vector<int> EvaluationIterations(const TrainConfig& config) {
  std::vector<int> at;
  for (int k = 1; k <= config.eval_points; ++k) {
    const int it =
        static_cast<int>((static_cast<long>(k) * config.iterations) / config.eval_points);
    if (it > 0 && (at.empty() || it != at.back())) at.push_back(it);
  }
  if (at.empty() || at.back() != config.iterations) at.push_back(config.iterations);
  return at;
}

}  // namespace

void TrainConfig::Validate() const {
  dataset.Validate();
  trainer.Validate("splat.");
  gaussians.Validate("gaussians.");
  Require(iterations >= 0, "iterations", "must be non-negative");
  Require(init == "depth" || init == "random" || init.ends_with(".ply"), "init",
          "must be depth, random or a .ply file");
  Require(init_points >= 1, "init_points", "must be at least 1");
  Require(exposure == "auto" || exposure == "off", "exposure", "must be auto or off");
  Require(init_views >= 1, "init_views", "must be at least 1");
  const double inverse = 1.0 / scale;
  Require(scale >= kMinTrainScale && scale <= 1.0 && std::abs(inverse - std::round(inverse)) < 1e-6,
          "scale", "must be 1/n for an integer n from 1 to 64 (1, 0.5, 0.25, ...)");
  Require(eval_every >= 0 && eval_every != 1, "eval_every",
          "must be 0 (no held-out frames) or at least 2");
  Require(eval_points >= 1, "eval_points", "must be at least 1");
  Require(renders >= 0, "renders", "must be non-negative");
  Require(densify_until >= 0.0 && densify_until <= 1.0, "densify_until", "must be in [0, 1]");
  Require(first_frame >= 0, "first_frame", "must be non-negative");
  Require(last_frame == -1 || last_frame > first_frame, "last_frame",
          "must be -1 or after first_frame");
  Require(frame_step >= 1, "frame_step", "must be at least 1");
}

ImageRgb8 DownscaleRgb(const ImageRgb8& image, int factor) {
  return eval::BoxDownscale(image, factor);
}

PinholeCamera DownscaleCamera(const PinholeCamera& camera, int factor) {
  return eval::BoxDownscaleCamera(camera, factor);
}

float SceneExtent(const std::vector<PosedImage>& images) {
  Vec3d centroid = Vec3d::Zero();
  std::vector<Vec3d> centres;
  for (const PosedImage& image : images) {
    centres.push_back(image.view.cam_from_world.Inverse().translation());
    centroid += centres.back();
  }
  if (centres.empty()) return 0.0f;
  centroid /= static_cast<double>(centres.size());
  double radius = 0.0;
  for (const Vec3d& c : centres) radius = std::max(radius, (c - centroid).norm());
  return static_cast<float>(1.1 * radius);
}

ImageRgb8 RenderToImage(splat::Renderer& renderer, const splat::Gaussians& gaussians,
                        const PosedImage& image) {
  return eval::QuantizeRender(renderer.Render(gaussians, image.view), image.exposure);
}

// With exposure "auto" and an exposure time on every view: each view's gain relative to the
// first training view's. Returns whether the gains were set.
bool SetExposureGains(const TrainConfig& config, PosedImages* images) {
  if (config.exposure != "auto") return false;
  for (const auto* list : {&images->train, &images->test}) {
    for (const PosedImage& image : *list) {
      if (!image.exposure_ms || !(*image.exposure_ms > 0.0)) return false;
    }
  }
  const double reference = *images->train.front().exposure_ms;
  for (auto* list : {&images->train, &images->test}) {
    for (PosedImage& image : *list) {
      image.exposure.gain = static_cast<float>(*image.exposure_ms / reference);
    }
  }
  return true;
}

ImageQuality EvaluateViews(splat::Renderer& renderer, const splat::Gaussians& gaussians,
                           const std::vector<PosedImage>& images) {
  ImageQuality quality;
  if (images.empty()) return quality;
  for (const PosedImage& image : images) {
    const std::vector<float> rendered = ToFloat(RenderToImage(renderer, gaussians, image));
    const std::vector<float> truth = ToFloat(image.rgb);
    quality.psnr += splat::Psnr(rendered.data(), truth.data(), static_cast<int>(truth.size()));
    quality.ssim +=
        splat::Ssim(rendered.data(), truth.data(), image.rgb.width(), image.rgb.height(), 3);
  }
  quality.psnr /= static_cast<double>(images.size());
  quality.ssim /= static_cast<double>(images.size());
  return quality;
}

TrainRunResult RunTraining(io::Dataset& dataset, const TrainConfig& config,
                           ProgressReporter* progress, const std::atomic<bool>* stop) {
  config.Validate();
  const io::SequenceInfo& info = dataset.info();
  const Undistorter undistorter(
      info.calibration.input, info.calibration.output, {},
      info.calibration_source.empty() ? info.path.string() : info.calibration_source);
  PosedImages images = LoadPosedImages(dataset, config, undistorter);
  const bool exposure_times = SetExposureGains(config, &images);
  const float extent = SceneExtent(images.train);
  spdlog::info("train: {} training and {} held-out views at {}x{}, scene extent {:.3f}",
               images.train.size(), images.test.size(), images.train[0].view.camera.width,
               images.train[0].view.camera.height, extent);

  splat::Gaussians initial;
  if (config.init == "depth") {
    initial = InitializeFromDepth(dataset, config, undistorter, images);
  } else if (config.init == "random") {
    initial = InitializeRandom(config, images, std::max(extent, 1e-3f));
  } else {
    initial = InitializeFromPly(config.init, config);
  }

  TrainRunResult result;
  result.train_views = static_cast<int>(images.train.size());
  result.test_views = static_cast<int>(images.test.size());
  result.width = images.train[0].view.camera.width;
  result.height = images.train[0].view.camera.height;
  result.initial_gaussians = initial.size();
  result.scene_extent = extent;
  result.exposure_times = exposure_times;

  splat::TrainerOptions trainer_options = config.trainer;
  splat::DensificationOptions& densification = trainer_options.densification;
  densification.stop_iteration =
      std::max(densification.start_iteration,
               std::min(densification.stop_iteration,
                        static_cast<int>(std::lround(config.densify_until * config.iterations))));
  splat::Trainer trainer(trainer_options, std::move(initial), std::max(extent, 1e-3f));
  splat::Renderer evaluator(config.trainer.render);
  std::vector<std::vector<float>> targets;
  targets.reserve(images.train.size());
  for (const PosedImage& image : images.train) targets.push_back(ToFloat(image.rgb));

  ViewSchedule schedule(result.train_views, config.seed);
  const std::vector<int> evaluate_at = EvaluationIterations(config);
  std::size_t next_evaluation = 0;
  Stopwatch train_watch;
  double train_s = 0.0;
  for (int it = 1; it <= config.iterations; ++it) {
    if (stop != nullptr && stop->load()) {
      result.interrupted = true;
      break;
    }
    const int v = schedule.Next();
    const PosedImage& image = images.train[static_cast<std::size_t>(v)];
    const splat::TrainStepStats stats = trainer.Step(
        image.view, targets[static_cast<std::size_t>(v)].data(), nullptr, image.exposure);
    result.final_loss = stats.loss;
    result.iterations = it;
    if (next_evaluation < evaluate_at.size() && it == evaluate_at[next_evaluation]) {
      train_s += train_watch.ElapsedSeconds();
      EvaluationPoint point{it, stats.num_gaussians,
                            EvaluateViews(evaluator, trainer.gaussians(),
                                          images.test.empty() ? images.train : images.test)};
      spdlog::info("train: iteration {}: {} Gaussians, held-out PSNR {:.2f} dB, SSIM {:.4f}", it,
                   point.num_gaussians, point.quality.psnr, point.quality.ssim);
      result.history.push_back(point);
      ++next_evaluation;
      train_watch.Restart();
    }
    if (progress != nullptr) {
      progress->Update(it, std::to_string(stats.num_gaussians) + " Gaussians | loss " +
                               std::to_string(stats.loss).substr(0, 6));
    }
  }
  train_s += train_watch.ElapsedSeconds();
  if (progress != nullptr) progress->Finish();
  result.train_s = train_s;
  result.timing = trainer.timing();

  const std::vector<PosedImage>& shown = images.test.empty() ? images.train : images.test;
  const int renders = result.interrupted ? 0 : config.renders;
  for (int k = 0; k < std::min<int>(renders, static_cast<int>(shown.size())); ++k) {
    const PosedImage& image = shown[static_cast<std::size_t>(k)];
    result.renders.emplace_back(RenderToImage(evaluator, trainer.gaussians(), image), image.rgb);
    result.render_indices.push_back(image.index);
  }
  result.gaussians = trainer.gaussians();
  return result;
}

}  // namespace mgso::system
