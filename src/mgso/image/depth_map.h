#pragma once
// Predicates on ground-truth depth maps (metres, 0 where unknown), for judging estimated
// depths against them: the synthetic sequences' and RGB-D datasets' depth images.

#include <cmath>

#include "mgso/image/image.h"

namespace mgso {

// True when the depth varies by more than `tolerance` (relative) within the 5×5
// neighbourhood, or the neighbourhood leaves the image: on an occlusion edge the pixel mixes
// two surfaces and its depth is ill-defined.
inline bool OnDepthEdge(const ImageF& depth, int x, int y, float tolerance = 0.03f) {
  const float z = depth(x, y);
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      if (!depth.InBounds(x + dx, y + dy)) return true;
      if (std::abs(depth(x + dx, y + dy) - z) > tolerance * z) return true;
    }
  }
  return false;
}

// True on a planar patch: no depth edge in the 5×5 neighbourhood, and the inverse depth
// (affine in the pixel coordinates on a plane) has vanishing second differences (below 0.1 %
// of it) across it.
inline bool OnDepthPlane(const ImageF& depth, int x, int y) {
  if (OnDepthEdge(depth, x, y)) return false;
  const float id = 1.0f / depth(x, y);
  for (int k = -2; k <= 2; ++k) {
    const float ddx =
        1.0f / depth(x - 2, y + k) + 1.0f / depth(x + 2, y + k) - 2.0f / depth(x, y + k);
    const float ddy =
        1.0f / depth(x + k, y - 2) + 1.0f / depth(x + k, y + 2) - 2.0f / depth(x + k, y);
    if (std::abs(ddx) > 1e-3f * id || std::abs(ddy) > 1e-3f * id) return false;
  }
  return true;
}

}  // namespace mgso
