#pragma once
#include <string_view>
// Adam over the flat Gaussian store (Kingma and Ba 2015, with PyTorch's bias correction and
// 3DGS's per-parameter learning rates and eps 1e-15).
//
// The moments are Gaussians of the parameters' shape, so every row operation that changes
// the map (clone, split, prune: see densification.h) applies the same Compact / AppendZeros
// to them and the rows stay aligned. New rows get zero moments, as in 3DGS
// (`cat_tensors_to_optimizer`); the step counter is one per optimizer and is not touched by
// row operations, so a new row is bias-corrected with the optimizer's step like every other.

#include <cstdint>
#include <span>

#include "mgso/splat/gaussians.h"
#include "mgso/util/thread_pool.h"

namespace mgso::splat {

struct AdamOptions {
  // Position rate × scene extent, decayed log-linearly from init to final over
  // position_lr_steps steps and constant after (3DGS `get_expon_lr_func`, no delay).
  double position_lr_init = 0.00016;
  double position_lr_final = 0.0000016;
  int position_lr_steps = 30000;
  double color_lr = 0.0025;           // f_dc
  double sh_rest_lr = 0.0025 / 20.0;  // f_rest
  double opacity_lr = 0.05;           // opacity logit
  double log_scale_lr = 0.005;
  double rotation_lr = 0.001;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-15;  // 3DGS's; small enough that rows with tiny gradients still move

  template <class V>
  void VisitFields(V&& v) {
    v("position_lr_init", position_lr_init);
    v("position_lr_final", position_lr_final);
    v("position_lr_steps", position_lr_steps);
    v("color_lr", color_lr);
    v("sh_rest_lr", sh_rest_lr);
    v("opacity_lr", opacity_lr);
    v("log_scale_lr", log_scale_lr);
    v("rotation_lr", rotation_lr);
    v("beta1", beta1);
    v("beta2", beta2);
    v("eps", eps);
  }
  // Throws InputError naming "splat.adam.<field>".
  // Errors name the options as `at` + field, their place in the configuration (default:
  // `mgso train`'s).
  void Validate(std::string_view at = "splat.adam.") const;
};

class Adam {
 public:
  // scene_extent: 3DGS's cameras_extent E (> 0), which scales the position rates.
  Adam(const AdamOptions& options, float scene_extent);

  // One bias-corrected Adam step of every parameter array, a fused pass over each (moments
  // and parameter updated together). grads has the shape of *params. Moments that have no
  // rows yet (a fresh optimizer) start at zero for all of params' rows. With a pool the
  // arrays are updated in chunks on its threads (every element alone: the same result).
  void Step(Gaussians* params, const Gaussians& grads, ThreadPool* pool = nullptr);

  // The position rate for schedule step `step` (0 gives init·E, ≥ position_lr_steps gives
  // final·E). Step() uses PositionLearningRate(step()).
  float PositionLearningRate(int step) const;
  // The rate the next Step() applies to parameter p.
  float LearningRate(Param p) const;
  // Steps taken so far.
  int step() const { return step_; }
  float scene_extent() const { return scene_extent_; }
  const AdamOptions& options() const { return options_; }

  Gaussians& first_moment() { return first_moment_; }
  Gaussians& second_moment() { return second_moment_; }
  const Gaussians& first_moment() const { return first_moment_; }
  const Gaussians& second_moment() const { return second_moment_; }

  // Row operations mirroring those on the parameters (both moments at once).
  // Gives the moments params' shape (zeros) if they have no rows yet; otherwise checks that
  // they already have it (a mismatch is a bug in whoever changed the rows).
  void EnsureMoments(const Gaussians& params);
  void AppendZeros(int n);
  void Compact(std::span<const std::uint8_t> keep);  // [N]
  // Zeros both moments of one parameter for every row (3DGS's opacity reset).
  void ZeroMoments(Param p);

 private:
  AdamOptions options_;
  float scene_extent_;
  int step_ = 0;
  Gaussians first_moment_;
  Gaussians second_moment_;
};

}  // namespace mgso::splat
