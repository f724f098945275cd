#pragma once
// A plain, single-threaded rasterizer in double precision that the tests hold the tile
// rasterizer to. No tiles, no SIMD: every pixel walks all visible Gaussians sorted by
// (depth, index) with the rule of rasterizer.h (box test, power test for conics that are not
// positive definite, α skip and clamp, transmittance stop), using std::exp. Test-only: it is
// O(pixels × Gaussians). The backward pass recomputes each pixel's
// contributors and applies the derivative formulas term by term.

#include <cstdint>
#include <vector>

#include "mgso/splat/projected.h"
#include "mgso/splat/raster_types.h"

namespace mgso::splat {

struct ReferenceRender {
  int width = 0;
  int height = 0;
  std::vector<double> color;                   // [H·W·3] including the background term
  std::vector<double> depth;                   // [H·W]   Σ α T z (always computed)
  std::vector<double> alpha;                   // [H·W]   1 − T_final
  std::vector<double> final_transmittance;     // [H·W]
  std::vector<std::int32_t> last_contributor;  // [H·W] Gaussian index of the last one added, −1
  // Per pixel, the smallest relative distance of any of its decisions (o·G vs min_alpha and
  // vs max_alpha, T' vs min_transmittance) to the threshold. A float implementation can
  // decide differently only where this is tiny (~1e-5 and below).
  std::vector<double> margin;  // [H·W]
  // A hash of every decision taken (box, skip, clamp, stop): equal hashes around a
  // finite-difference step mean no decision changed.
  std::uint64_t decision_hash = 0;
};

struct ReferenceGradients {
  std::vector<double> mean2d;      // [N, 2]
  std::vector<double> conic;       // [N, 3] full ∂L/∂B convention
  std::vector<double> opacity;     // [N]
  std::vector<double> rgb;         // [N, 3]
  std::vector<double> depth;       // [N]
  std::vector<double> abs_mean2d;  // [N, 2]
};

ReferenceRender ReferenceRasterize(const ProjectedGaussians& gaussians,
                                   const RasterOptions& options);

ReferenceGradients ReferenceRasterizeBackward(const ProjectedGaussians& gaussians,
                                              const RasterOptions& options,
                                              const PixelGradients& pixel_grads);

}  // namespace mgso::splat
