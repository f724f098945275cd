#pragma once
// Images the rasterizer writes and the per-pixel gradients its backward pass takes.
// Row-major, pixel (x, y) at index y·width + x; colour interleaved RGB.

#include <cstdint>
#include <vector>

namespace mgso::splat {

struct RasterOptions {
  float background[3] = {0.0f, 0.0f, 0.0f};
  bool render_depth = true;  // also write `depth` (alpha-weighted camera z)
  // Compositing constants (3DGS / gsplat): α = min(max_alpha, o·G); skip α < min_alpha;
  // stop before T would fall below min_transmittance.
  float max_alpha = 0.99f;
  float min_alpha = 1.0f / 255.0f;
  float min_transmittance = 1e-4f;
  // A pixel also stops once T has fallen below this (after adding the Gaussian that took
  // it there). 0: never (a full render). For renders that only ask whether the alpha
  // reaches 1 − saturation_transmittance (the mapper's seeding test): the alpha is exact
  // below that and at least that elsewhere, and a saturated tile ends early.
  float saturation_transmittance = 0.0f;
  int num_threads = 0;  // 0: one per hardware thread
};

struct RenderOutput {
  int width = 0;
  int height = 0;
  std::vector<float> color;  // [H·W·3] Σ α_i T_i c_i + T_final·background
  std::vector<float> depth;  // [H·W]   Σ α_i T_i z_i (divide by alpha for the mean)
  std::vector<float> alpha;  // [H·W]   1 − T_final
  std::vector<float> final_transmittance;      // [H·W]   T_final
  std::vector<std::int32_t> num_contributors;  // [H·W] last contributing list position + 1
};

// ∂L/∂ of the rendered images; empty depth or alpha means zero.
struct PixelGradients {
  std::vector<float> color;  // [H·W·3]
  std::vector<float> depth;  // [H·W] or empty
  std::vector<float> alpha;  // [H·W] or empty
};

}  // namespace mgso::splat
