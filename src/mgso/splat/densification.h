#pragma once
// Adaptive density control: clone, split, prune and opacity reset of the Gaussian map, as
// in 3DGS (Kerbl et al. 2023, `densify_and_prune`) or AbsGS (Ye et al. 2024, which splits on
// the homodirectional gradient Σ|∂L_p/∂μ₂| so that large Gaussians whose per-pixel
// gradients cancel still get split).
//
// Two layers, as gsplat's strategy/ops split:
// - the row operations (AppendGaussians, DuplicateGaussians, SplitGaussians,
//   RemoveGaussians, ResetOpacity, PruneByOpacity) are the only code that changes the rows,
//   and each applies the same change to the parameters, both Adam moments and the
//   densification statistics, so they cannot drift out of alignment;
// - Densifier holds the statistics and the schedule and decides which rows to touch.
//
// Row order after a densification step: the surviving original rows in order, then the
// clones, then the split children (3DGS's order).

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mgso/splat/adam.h"
#include "mgso/splat/gaussians.h"
#include "mgso/splat/projected.h"
#include "mgso/util/random.h"
#include "mgso/util/thread_pool.h"

namespace mgso::splat {

enum class DensificationStrategy {
  kOriginal,  // "3dgs": clone and split on the mean NDC gradient ‖∂L/∂μ₂‖
  kAbsGs,  // "absgs": clone on ‖∂L/∂μ₂‖, split on the homodirectional ‖Σ|∂L_p/∂μ₂|‖
};

struct DensificationOptions {
  std::string strategy = "3dgs";  // "3dgs" or "absgs"
  // Densify every `interval` iterations while start_iteration < iteration < stop_iteration.
  // 3DGS: every 100 from 500 to 15000. The MGSO paper densifies every 1000.
  int interval = 100;
  int start_iteration = 500;
  int stop_iteration = 15000;
  // Mean per-view ‖(∂L/∂u·W/2, ∂L/∂v·H/2)‖ (3DGS's NDC gradient) that triggers a clone or
  // (3DGS) a split.
  double grad_threshold = 0.0002;
  // AbsGS: mean homodirectional gradient, same scaling, that triggers a split.
  double abs_grad_threshold = 0.0004;
  // Gaussians with max scale ≤ percent_dense · extent are cloned, larger ones split (3DGS
  // 0.01; AbsGS's code uses 0.001).
  double percent_dense = 0.01;
  double min_opacity = 0.005;  // prune below
  // Once past the first opacity reset (iteration > opacity_reset_interval; from the start
  // when resets are off), also prune Gaussians whose largest screen radius since the last
  // step exceeds max_screen_radius px, or whose max scale exceeds max_world_size · extent.
  // 0 switches either test off. (3DGS's code zeroes its max_radii2D in densification_postfix
  // before this test, so there the screen limit never fires; here it does, as the paper
  // describes.)
  double max_screen_radius = 20.0;
  double max_world_size = 0.1;
  // Every opacity_reset_interval iterations (before stop_iteration), o ← min(o,
  // opacity_reset_value) and the opacity moments are zeroed; 0 = never.
  int opacity_reset_interval = 3000;
  double opacity_reset_value = 0.01;
  // A split replaces a Gaussian by split_count children drawn from it, with scales divided
  // by split_scale_factor (3DGS: 2 children, s / (0.8·2)).
  int split_count = 2;
  double split_scale_factor = 1.6;
  std::uint64_t seed = 0;  // of the split samples

  template <class V>
  void VisitFields(V&& v) {
    v("strategy", strategy);
    v("interval", interval);
    v("start_iteration", start_iteration);
    v("stop_iteration", stop_iteration);
    v("grad_threshold", grad_threshold);
    v("abs_grad_threshold", abs_grad_threshold);
    v("percent_dense", percent_dense);
    v("min_opacity", min_opacity);
    v("max_screen_radius", max_screen_radius);
    v("max_world_size", max_world_size);
    v("opacity_reset_interval", opacity_reset_interval);
    v("opacity_reset_value", opacity_reset_value);
    v("split_count", split_count);
    v("split_scale_factor", split_scale_factor);
    v("seed", seed);
  }
  // Throws InputError naming "splat.densification.<field>".
  // Errors name the options as `at` + field, their place in the configuration (default:
  // `mgso train`'s).
  void Validate(std::string_view at = "splat.densification.") const;
  // The parsed `strategy` (call after Validate).
  DensificationStrategy strategy_kind() const;
};

// Per-Gaussian statistics gathered between densification steps.
struct DensificationStats {
  std::vector<float> grad_sum;           // [N] Σ over views of the NDC gradient norm
  std::vector<float> abs_grad_sum;       // [N] Σ over views of the homodirectional norm
  std::vector<std::int32_t> count;       // [N] views in which the Gaussian was visible
  std::vector<std::int32_t> max_radius;  // [N] largest max(r_x, r_y) in px

  int size() const { return static_cast<int>(count.size()); }
  // n rows of zero statistics.
  void Reset(int n);
  void AppendZeros(int n);
  void Compact(std::span<const std::uint8_t> keep);  // [N]
  // Mean gradient of row i (0 for a row never seen).
  float MeanGrad(int i) const;
  float MeanAbsGrad(int i) const;
};

// --- Row operations. `adam` and `stats` may be null (nothing to keep aligned); non-null
// --- moments and statistics must have the parameters' rows (statistics may have none,
// --- meaning "not gathering": they stay empty).

// Appends `rows` (new Gaussians, same sh_degree) with zero moments and zero statistics.
void AppendGaussians(const Gaussians& rows, Gaussians* params, Adam* adam,
                     DensificationStats* stats);
// Appends an identical copy of each listed row (3DGS's clone).
void DuplicateGaussians(std::span<const std::int32_t> rows, Gaussians* params, Adam* adam,
                        DensificationStats* stats);
// Replaces each listed row by `count` children at μ + R(q)·(s ⊙ z), z ~ 𝒩(0, I) (Box-Muller
// from rng), with log-scale ŝ − log(scale_factor) and the parent's other attributes; the
// children are appended, the parents removed.
void SplitGaussians(std::span<const std::int32_t> rows, int count, float scale_factor,
                    SplitMix64* rng, Gaussians* params, Adam* adam, DensificationStats* stats);
// Keeps the rows with keep[i] != 0.
void RemoveGaussians(std::span<const std::uint8_t> keep, Gaussians* params, Adam* adam,
                     DensificationStats* stats);
// o ← min(o, max_opacity) (on the logit, so unaffected rows keep their exact bits) and both
// opacity moments zeroed, so that Adam does not push the old opacities straight back.
void ResetOpacity(float max_opacity, Gaussians* params, Adam* adam);
// Removes the Gaussians with o < min_opacity; returns how many.
int PruneByOpacity(float min_opacity, Gaussians* params, Adam* adam,
                   DensificationStats* stats = nullptr);

// What one Densifier::Step did.
struct DensifyResult {
  bool densified = false;  // a clone/split/prune pass ran
  bool opacity_reset = false;
  int cloned = 0;  // rows copied
  int split = 0;   // parents replaced (split · split_count children added)
  int pruned = 0;  // rows removed by the prune tests (not counting split parents)
  // After a pass: for every row, the row before the pass it is (survivor) or came from
  // (clone, split child), so that data kept beside the rows can follow them (the mapper's
  // host keyframes). Empty when no pass ran.
  std::vector<std::int32_t> origin;
};

class Densifier {
 public:
  explicit Densifier(const DensificationOptions& options);

  // Adds one rendered view's statistics. grads and radius are that view's, one row per
  // Gaussian of the map; a row with radius (0, 0) was not visible and gets nothing. Rows
  // beyond the statistics' current ones (Gaussians appended since the last step) start at
  // zero. Rows are independent: the result is the same with or without a pool (not owned;
  // null runs on the calling thread).
  void AccumulateStats(const ProjectedGradients& grads,
                       const std::vector<std::int32_t>& radius,  // [N, 2]
                       int width, int height, ThreadPool* pool = nullptr);

  // Call once after every training iteration (1-based: the number of iterations done).
  // Densifies and prunes on the schedule, then resets opacities on theirs; clears the
  // statistics after densifying. Keeps *params, adam's moments and the statistics aligned.
  DensifyResult Step(int iteration, Gaussians* params, Adam* adam, float scene_extent);

  const DensificationOptions& options() const { return options_; }
  const DensificationStats& stats() const { return stats_; }
  // For row operations outside Step (e.g. PruneByOpacity(..., &densifier.stats())).
  DensificationStats& stats() { return stats_; }

 private:
  DensifyResult DensifyAndPrune(int iteration, Gaussians* params, Adam* adam, float extent);

  DensificationOptions options_;
  DensificationStrategy strategy_;
  DensificationStats stats_;
  SplitMix64 rng_;
};

}  // namespace mgso::splat
