#pragma once
// What the projection hands the rasterizer for one view, and the gradients that flow back.
// Structure of arrays, one row per Gaussian of the map (culled rows have radius 0 and are
// never binned), so indices are the map's.

#include <cstdint>
#include <vector>

namespace mgso::splat {

struct ProjectedGaussians {
  int width = 0;
  int height = 0;
  std::vector<float> mean2d;  // [N, 2] pixel (u, v), integer pixel centres
  std::vector<float> conic;  // [N, 3] (A, B, C): Σ₂⁻¹ = [[A, B], [B, C]], Σ₂ dilated by 0.3
  std::vector<float> opacity;        // [N] o = sigmoid(ô)
  std::vector<float> rgb;            // [N, 3] view-dependent colour, ≥ 0
  std::vector<float> depth;          // [N] camera z
  std::vector<std::int32_t> radius;  // [N, 2] (r_x, r_y) pixel extent; (0, 0) = culled
  int size() const { return static_cast<int>(opacity.size()); }
  void Resize(int n);
};

// ∂L/∂ of the rasterizer's inputs. The conic convention: `conic[1]` is the full ∂L/∂B of
// the power −½(A dx² + C dy²) − B dx dy (B appears once, not as two symmetric entries).
struct ProjectedGradients {
  std::vector<float> mean2d;   // [N, 2]
  std::vector<float> conic;    // [N, 3]
  std::vector<float> opacity;  // [N]   ∂L/∂o (the activated opacity)
  std::vector<float> rgb;      // [N, 3]
  std::vector<float> depth;    // [N]   from the depth image's gradient
  // AbsGS's homodirectional gradient: Σ over pixels of (|∂L_p/∂u|, |∂L_p/∂v|).
  std::vector<float> abs_mean2d;  // [N, 2]
  void Resize(int n);             // and zero
};

}  // namespace mgso::splat
