#pragma once
// The tile rasterizer: front-to-back α compositing of projected Gaussians (3DGS's rule) and
// its backward pass, on the CPU.
//
// Rule, per pixel p = (x, y) and per Gaussian of its tile's list (front to back; the list
// holds the Gaussians whose box contains p, see tile_binning.h):
//   d = (u − x, v − y),  power = −½(A dx² + C dy²) − B dx dy;  skip if power > 0 (only
//   for conics that are not positive definite: for the others power ≤ 0 holds exactly and
//   a float rounding just above 0 next to the mean must not drop the pixel);
//   o·G = FastExp2(log₂e·power + log₂ o),  α = min(max_alpha, o·G);  skip if α < min_alpha;
//   T' = T(1 − α);  if T' < min_transmittance stop (this Gaussian is not added);
//   C += α T c,  D += α T z,  T = T';  if T < saturation_transmittance stop (an option for
//   alpha tests; 0 by default).
// Outputs: colour C + T·background, depth D, alpha 1 − T, final T, and n_contrib = position
// in the tile list of the last Gaussian added, + 1.
//
// Backward walks each pixel's list back to front from n_contrib with the same rules,
// recovering T_k = T_{k+1} / (1 − α_k), and gives ∂L/∂ of rgb, opacity, mean2d, conic (the
// full ∂L/∂B), depth, and AbsGS's Σ_p |∂L_p/∂mean2d|. Where o·G > max_alpha, α is the
// constant max_alpha, so nothing flows to o, G, mean or conic from that pixel.
//
// Speed: tiles run in parallel on the rasterizer's pool. A tile's pixels are processed per
// Gaussian as rows of float lanes (a SIMD vector holds 16 pixels with AVX-512, 8 with AVX,
// else 4), over only the rows and columns the Gaussian can reach (the instance's span).
// Nothing is allocated per call once the buffers have grown. Not thread-safe: one
// Rasterizer per rendering thread.
//
// Determinism: the backward pass writes each (tile, Gaussian) pair's gradient into its own
// slot (aligned with the binned instance list) and sums the slots of every Gaussian in a
// fixed order, so results are bit for bit the same for any thread count (no atomics).

#include <memory>
#include <vector>

#include "mgso/splat/projected.h"
#include "mgso/splat/raster_types.h"
#include "mgso/splat/tile_binning.h"
#include "mgso/util/thread_pool.h"

namespace mgso::splat {

// 2^x for x ≤ 0 (inputs below −126 give 2^−126): range reduction x = n + r, |r| ≤ ½, and a
// degree-5 polynomial for 2^r; relative error below 1e-6 (measured ~3e-7). The
// rasterizer's forward and backward use exactly this function (in SIMD form), so the skip
// and clamp decisions agree between them. FastExp2(0) == 1 exactly.
float FastExp2(float x);

// A > 0, C > 0 and AC − B² > 0 (in float).
inline bool IsPositiveDefinite(float a, float b, float c) {
  return a > 0.0f && c > 0.0f && a * c - b * b > 0.0f;
}

class Rasterizer {
 public:
  explicit Rasterizer(RasterOptions options = {});
  ~Rasterizer();
  Rasterizer(const Rasterizer&) = delete;
  Rasterizer& operator=(const Rasterizer&) = delete;

  // Renders an image of gaussians.width × gaussians.height. `out`'s buffers are resized
  // (not reallocated once large enough); depth is left empty when !render_depth.
  void Forward(const ProjectedGaussians& gaussians, RenderOutput* out);

  // After Forward(gaussians, out) with the same `gaussians` and its `output`: overwrites
  // `grads` (resized to gaussians.size(); Gaussians that were not drawn get zeros). Empty
  // depth or alpha gradients mean zero.
  void Backward(const ProjectedGaussians& gaussians, const RenderOutput& output,
                const PixelGradients& pixel_grads, ProjectedGradients* grads);

  const RasterOptions& options() const { return options_; }
  // The binning of the last Forward (tile lists, instance counts).
  const TileBinning& binning() const { return binning_; }
  int num_threads() const { return pool_->num_threads(); }
  // Runs on another component's pool from now on (not owned: it must outlive this object or
  // last until the next UsePool), so that a renderer's stages share one set of threads
  // (Renderer::SetNumThreads replaces both).
  void UsePool(ThreadPool* pool);

  // Per depth rank: what the tile loops read, in one cache line. The power is kept in base
  // 2 with log₂ o added (power₂ = a dx² + b dx dy + c dy² + log₂ o = log₂(o·G)), so that one
  // exponential gives o·G.
  struct alignas(64) GaussianRecord {
    float u, v;     // mean
    float a, b, c;  // log₂e · (−½A, −B, −½C)
    float opacity;
    float log2_opacity;
    float rgb[3];
    float depth;
    float power_limit;  // +∞ for positive-definite conics, else log₂ o (power ≤ 0, see above)
  };

 private:
  void PackRecords(const ProjectedGaussians& gaussians);
  void ReduceSlots(ProjectedGradients* grads);

  RasterOptions options_;
  std::unique_ptr<ThreadPool> own_pool_;  // null while on another's (UsePool)
  ThreadPool* pool_;
  TileBinning binning_;
  std::vector<GaussianRecord> records_;  // [num_ranked]
  std::vector<float> slot_grads_;        // [num_instances, kSlotValues]
};

}  // namespace mgso::splat
