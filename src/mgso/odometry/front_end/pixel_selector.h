#pragma once
// DSO's pixel selector (PixelSelector2::makeHists / makeMaps / select): picks well-spread
// pixels with strong, locally dominant gradients from a frame pyramid, as candidates for
// new points (immature points of a keyframe, the initializer's points, the densification).
//
// Method, as DSO:
// - Adaptive thresholds. Level 0 is split into block_size² blocks. Per block, the
//   histogram of int(|∇I|) clipped to max_gradient_bin gives the hist_cut quantile
//   (setting_minGradHistCut = 0.5, the median) plus hist_add (setting_minGradHistAdd = 7).
//   Each block's threshold is then the mean over its 3×3 neighbourhood of blocks, squared
//   (it is compared with |∇I|²).
// - Nested cells with a "potential" pot. In each pot×pot cell the level-0 pixel with
//   |∇I|² > TH·thFactor maximising |∇I·d| is selected (type 1), d one of 16 directions drawn
//   per cell (so that the selected gradients do not all point the same way). A 2pot×2pot
//   cell with no such pixel may take the pixel maximising |∇I·d| whose level-1 |∇I|² beats
//   level_downweight·TH·thFactor (type 2); a 4pot×4pot cell with neither, one whose level-2
//   |∇I|² beats level_downweight³·TH·thFactor (type 4). A candidate of a finer type cancels
//   the coarser candidates of its enclosing cells. Pixels within `border` of the image edge
//   are never selected.
// - The count behaves like K / (pot + 1)², K depending on the image, so after a run
//   ideal = sqrt(have·(pot + 1)² / target) − 1 (at least 1) is the potential that would
//   have met the target; it becomes the next call's starting potential.
//
// Deviations from DSO:
// - DSO re-runs once, when have < 0.8·target (pot decreases by at least 1, while pot > 1) or
//   have > 4·target (pot increases by at least 1). Here re-runs repeat up to max_reruns
//   times and the lower bound is min_fraction = 0.9, so that the count lands within ±10 % of
//   the target (MGSO's requirement for targets 500–8000 at 640×480).
// - DSO then keeps each pixel with probability target/have when have > 0.95·target; here,
//   when have > target, exactly `target` pixels are kept, drawn uniformly at random
//   (selection sampling), otherwise all are kept.
// - All randomness (cell directions, subsampling) comes from Options::seed: a call is a
//   pure function of (frame, target, threshold_factor, seed, starting potential). DSO draws
//   from a fixed table indexed by a running count.
// - The 16 directions are the axes at angles k·π/16 (|∇I·d| does not depend on d's sign);
//   DSO hard-codes 16 vectors.
// - Blocks are counted with ceil division, so a partial block at the right or bottom edge
//   has its own threshold (DSO's w/32 × h/32 leaves the remainder without a block of its
//   own). In a block of very few pixels the quantile rule (first bin whose cumulative count
//   exceeds n·cut + 0.5) can be unreachable; the bound is capped at n − 0.5. A block with
//   no counted pixel (only the one-pixel image border, whose gradient is zero and which the
//   histogram skips, as DSO) is left out of its neighbours' 3×3 means.
//
// Selection density is the caller's: `target` is an argument of Select (DSO's keyframes
// take 1500–2000; MGSO's densification asks for 3–5× more from its own selector, whose
// potential then adapts to that target).
//
// Not thread-safe: the potential and scratch buffers are state; use one selector per thread.

#include <cstdint>
#include <string_view>
#include <vector>

#include "mgso/image/image.h"
#include "mgso/odometry/front_end/frame.h"

namespace mgso::odometry {

struct SelectedPixel {
  int x = 0;     // level-0 column
  int y = 0;     // level-0 row
  int type = 1;  // 1, 2 or 4: the pyramid level's scale (1, 2, 4) whose gradient selected it
  bool operator==(const SelectedPixel&) const = default;
};

struct PixelSelectorOptions {
  int block_size = 32;             // threshold blocks (DSO: 32×32)
  double hist_cut = 0.5;           // setting_minGradHistCut: quantile of |∇I| per block
  double hist_add = 7.0;           // setting_minGradHistAdd: added to that quantile
  int max_gradient_bin = 48;       // |∇I| histogram clipped at this value (DSO: 48)
  double level_downweight = 0.75;  // setting_gradDownweightPerLevel (types 2 and 4)
  int initial_potential = 3;       // DSO's starting currentPotential
  int border = 4;                  // pixels within this distance of the edge are skipped
  double min_fraction = 0.9;       // re-run with a smaller pot while have < this·target
  double max_fraction = 4.0;       // re-run with a larger pot while have > this·target
  int max_reruns = 3;              // DSO: 1
  std::uint64_t seed = 3141592;    // cell directions and subsampling

  template <typename V>
  void VisitFields(V&& v) {
    v("block_size", block_size);
    v("hist_cut", hist_cut);
    v("hist_add", hist_add);
    v("max_gradient_bin", max_gradient_bin);
    v("level_downweight", level_downweight);
    v("initial_potential", initial_potential);
    v("border", border);
    v("min_fraction", min_fraction);
    v("max_fraction", max_fraction);
    v("max_reruns", max_reruns);
    v("seed", seed);
  }
  // Throws InputError naming the option.
  // Errors name the option as `at` + field: its place in the configuration (the selection of
  // the window's points by default; the initializer's own is odometry.initializer.selector.).
  void Validate(std::string_view at = "odometry.selection.") const;
};

class PixelSelector {
 public:
  using Options = PixelSelectorOptions;

  // Validates the options (InputError).
  explicit PixelSelector(Options options = {});

  // Selects about `target` (≥ 1) pixels of level 0, in row-major order, without
  // duplicates. `threshold_factor` scales every threshold (1 for keyframes; DSO's
  // initializer uses 2). Uses levels 1 and 2 for types 2 and 4 when the pyramid has them.
  // Updates the potential for the next call.
  std::vector<SelectedPixel> Select(const FramePyramid& frame, int target,
                                    float threshold_factor = 1.0f);

  // Per block (block column, block row): the smoothed, squared threshold TH that level-0
  // |∇I|² is compared with; ceil(w / block_size) × ceil(h / block_size).
  ImageF BlockThresholds(const FramePyramid& frame) const;

  // The starting potential of the next Select.
  int potential() const { return potential_; }
  void ResetPotential() { potential_ = options_.initial_potential; }
  // The potential and count of the last Select's final run (before subsampling).
  int last_potential() const { return last_potential_; }
  int last_candidates() const { return last_candidates_; }

  const Options& options() const { return options_; }

 private:
  // makeHists on level 0: the smoothed squared threshold per block.
  void ComputeThresholds(const ImageF& squared_gradient, ImageF* thresholds) const;
  // select: marks types in map_ (cleared first) for one potential; returns the count.
  // Reads scaled_thresholds_ and column_block_, which Select prepares.
  int SelectWithPotential(const FramePyramid& frame, int pot);

  Options options_;
  int potential_;
  int last_potential_;
  int last_candidates_ = 0;
  // Scratch reused across calls, so that a call allocates only its result.
  ImageF thresholds_;
  std::vector<std::uint8_t> bin_of_floor_;  // [(max_bin + 1)²] histogram bin of int(|∇I|²)
  std::vector<float> scaled_thresholds_;    // [3, blocks]: TH·f, dw·TH·f, dw³·TH·f
  std::vector<int> column_block_;           // [w] block column of each level-0 column
  std::vector<std::uint8_t> map_;           // [h, w] type per level-0 pixel, 0 = not selected
};

}  // namespace mgso::odometry
