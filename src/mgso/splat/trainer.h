#pragma once
// One 3DGS training iteration on a posed image (render → L1 + SSIM loss → backward → Adam
// → densification statistics → densify/prune on schedule), with the state that must stay
// aligned row by row: the map, its gradients, Adam's moments and the densifier's
// statistics. `mgso train` drives it over a posed dataset; the online mapper drives it over
// the keyframes the odometry sends.
//
// Not thread-safe: owned by the thread that trains.

#include <string_view>
#include <vector>

#include "mgso/splat/adam.h"
#include "mgso/splat/densification.h"
#include "mgso/splat/gaussians.h"
#include "mgso/splat/image_loss.h"
#include "mgso/splat/renderer.h"
#include "mgso/util/timer.h"

namespace mgso::splat {

struct TrainerOptions {
  RenderOptions render;
  ImageLossOptions loss;
  AdamOptions adam;
  DensificationOptions densification;

  template <class V>
  void VisitFields(V&& v) {
    v("render", render);
    v("loss", loss);
    v("adam", adam);
    v("densification", densification);
  }
  // Errors name the options as `at` + field, their place in the configuration (default:
  // `mgso train`'s).
  void Validate(std::string_view at = "splat.") const;
};

struct TrainStepStats {
  double loss = 0.0;
  int num_gaussians = 0;  // after the step
  DensifyResult densify;  // what densification did this step (zeros off schedule)
};

class Trainer {
 public:
  // scene_extent: 3DGS's cameras_extent (scales the position learning rate and the
  // densification size thresholds).
  Trainer(TrainerOptions options, Gaussians initial, float scene_extent);

  // One iteration on `target` (row-major RGB in [0, 1], the view's camera size), with an
  // optional per-pixel weight mask in [0, 1]. The loss compares `exposure` applied to the
  // render with the target, so a target taken at another exposure trains the map's
  // reference colours.
  TrainStepStats Step(const View& view, const float* target, const float* mask = nullptr,
                      ColourAffine exposure = {});

  // New Gaussians (e.g. from a new keyframe) with zero optimizer state.
  void AddGaussians(const Gaussians& more);
  // Moves the listed rows rigidly (splat::MoveRows); the optimizer's state stays.
  void MoveGaussians(const SE3d& motion, std::span<const std::int32_t> rows) {
    MoveRows(motion, rows, &gaussians_);
  }

  const Gaussians& gaussians() const { return gaussians_; }
  int iteration() const { return iteration_; }
  float scene_extent() const { return scene_extent_; }
  const Renderer& renderer() const { return renderer_; }
  // Threads of the step's data-parallel stages: projection, rasterizer and the loss share
  // one pool of n (0: one per hardware thread; worker_priority as ThreadPool's).
  void SetNumThreads(int n, std::string_view worker_priority = "normal");
  const TrainerOptions& options() const { return options_; }
  // Per-stage times of the steps so far (render, loss, backward, adam, densify).
  const TimingStats& timing() const { return timing_; }

 private:
  TrainerOptions options_;
  Gaussians gaussians_;
  Gaussians gradients_;
  std::vector<float> exposed_;  // [H·W·3] the render with the view's exposure applied
  float scene_extent_;
  Renderer renderer_;
  ImageLoss loss_;
  Adam adam_;
  Densifier densifier_;
  PixelGradients pixel_gradients_;  // ∂L/∂colour [H·W·3] of the step; no depth/alpha terms
  TimingStats timing_;
  int iteration_ = 0;
};

}  // namespace mgso::splat
