#pragma once
// Offline 3DGS training on a posed dataset (the `mgso train` command): the frames with
// ground-truth poses, every eval_every-th held out for evaluation, Gaussians initialized from
// the dataset's depth, a point cloud / 3DGS map, or at random, then `iterations` training
// steps, with the held-out PSNR/SSIM measured along the way.

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mgso/io/dataset.h"
#include "mgso/io/dataset_options.h"
#include "mgso/splat/initialization.h"
#include "mgso/splat/trainer.h"
#include "mgso/util/progress.h"
#include "mgso/util/timer.h"

namespace mgso::system {

// The smallest image scale: 1/64 of a 640-pixel-wide frame is 10 pixels, about the least a
// training image can have (the SSIM window is 11 pixels).
inline constexpr double kMinTrainScale = 1.0 / 64;

struct TrainConfig {
  io::DatasetOptions dataset;
  splat::TrainerOptions trainer;
  splat::InitializationOptions gaussians;
  int iterations = 3000;
  // "depth" (back-project the dataset's depth images), "random", or a .ply path: a point
  // cloud (x y z [red green blue]) or a 3DGS map (f_dc_0 … properties), loaded as is.
  std::string init = "depth";
  int init_points = 20000;  // depth / random initialization: number of points
  int init_views = 16;      // depth initialization: training views sampled (evenly)
  double scale = 1.0;       // image scale; 1/scale must be an integer (2×2, 4×4 box means)
  int eval_every = 8;       // frames with index % eval_every == 0 are held out; 0: none
  int eval_points = 6;      // held-out evaluations along the run (the last at the end)
  int renders = 3;          // held-out renders written beside their ground truth
  // Densification (and with it the opacity resets) stops at this fraction of the run, as
  // 3DGS's 15k of 30k: the Gaussians settle before the end, and no opacity reset lands on
  // the final map. splat.densification.stop_iteration still caps it.
  double densify_until = 0.5;
  std::uint64_t seed = 1;  // view order and initialization sampling
  int first_frame = 0;
  int last_frame = -1;  // exclusive; −1: all
  int frame_step = 1;
  // "auto": when every posed frame has an exposure time (DSO times.txt), each view trains
  // and is evaluated through the gain t_i / t_ref, t_ref the first training view's, so the
  // map holds that exposure's colours (as the mapper's mapping.exposure "times"); "off":
  // every image as it is.
  std::string exposure = "auto";

  template <class V>
  void VisitFields(V&& v) {
    v("iterations", iterations);
    v("init", init);
    v("init_points", init_points);
    v("init_views", init_views);
    v("scale", scale);
    v("eval_every", eval_every);
    v("eval_points", eval_points);
    v("renders", renders);
    v("densify_until", densify_until);
    v("seed", seed);
    v("first_frame", first_frame);
    v("last_frame", last_frame);
    v("frame_step", frame_step);
    v("exposure", exposure);
    v("dataset", dataset);
    v("splat", trainer);
    v("gaussians", gaussians);
  }
  void Validate() const;
};

// A training or held-out image: its view at the training scale and its colour.
struct PosedImage {
  int index = 0;
  double timestamp = 0.0;
  splat::View view;
  ImageRgb8 rgb;
  std::optional<double> exposure_ms;  // the frame's, when the dataset records it
  splat::ColourAffine exposure;       // applied to the map's render to compare with rgb
};

struct ImageQuality {
  double psnr = 0.0;  // dB, mean over the views
  double ssim = 0.0;
};

struct EvaluationPoint {
  int iteration = 0;
  int num_gaussians = 0;
  ImageQuality quality;
};

struct TrainRunResult {
  splat::Gaussians gaussians;
  std::vector<EvaluationPoint> history;  // held-out quality along the run
  int train_views = 0;
  int test_views = 0;
  int width = 0;
  int height = 0;
  int initial_gaussians = 0;
  float scene_extent = 0.0f;
  bool exposure_times = false;  // the views were trained and evaluated at their exposure
  double train_s = 0.0;         // training steps only (no loading, no evaluation)
  int iterations = 0;           // done (fewer than asked when interrupted)
  bool interrupted = false;     // stopped by `stop`: no final evaluation or renders
  double final_loss = 0.0;
  TimingStats timing;
  // The first `renders` held-out views: render (clamped, 8-bit) and ground truth.
  std::vector<std::pair<ImageRgb8, ImageRgb8>> renders;
  std::vector<int> render_indices;
};

// `stop` (e.g. set by a signal handler) ends the training after the current iteration; the
// result then holds the map as it is (a checkpoint) and skips the final evaluation.
TrainRunResult RunTraining(io::Dataset& dataset, const TrainConfig& config,
                           ProgressReporter* progress, const std::atomic<bool>* stop = nullptr);

// `mgso train` holds every frame in memory: its 8-bit colour and, for training views, the
// float target (15 bytes per pixel in all). Throws InputError naming the dataset when
// `frames` frames of width × height need more than half of `physical_bytes` (0: unknown,
// no check), so that a long sequence fails up front with what to change instead of in an
// allocation halfway through loading.
void RequireFramesFitInMemory(long long frames, int width, int height,
                              std::uintmax_t physical_bytes, const std::string& dataset);

// Box-downscales by an integer factor; the camera moves with it (pixel centres at integer
// coordinates: c' = (c + ½)/f − ½, f' = f/factor).
ImageRgb8 DownscaleRgb(const ImageRgb8& image, int factor);
PinholeCamera DownscaleCamera(const PinholeCamera& camera, int factor);

// 3DGS's cameras_extent: 1.1 × the largest distance of a camera centre from their centroid.
float SceneExtent(const std::vector<PosedImage>& images);

// Mean PSNR / SSIM of the renders (clamped to [0, 1] and quantized to 8 bits, as 3DGS
// evaluates saved images) against the images.
ImageQuality EvaluateViews(splat::Renderer& renderer, const splat::Gaussians& gaussians,
                           const std::vector<PosedImage>& images);

// The render of `view` clamped to [0, 1], as an 8-bit image.
ImageRgb8 RenderToImage(splat::Renderer& renderer, const splat::Gaussians& gaussians,
                        const splat::View& view);

}  // namespace mgso::system
