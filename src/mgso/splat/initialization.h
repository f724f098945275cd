#pragma once
// New Gaussians from coloured points (3DGS's create_from_pcd): isotropic log-scale from the
// mean squared distance to the 3 nearest neighbours (simple-knn's distCUDA2, floored),
// identity rotation, opacity 0.1, f_dc = (rgb − 0.5)/C0.

#include <cstdint>
#include <string_view>
#include <vector>

#include "mgso/geometry/types.h"
#include "mgso/splat/gaussians.h"

namespace mgso::splat {

struct InitializationOptions {
  float initial_opacity = 0.1f;
  int neighbours = 3;
  float min_scale = 1e-7f;  // floor of √(mean squared neighbour distance); metres
  // 0: no cap; otherwise the initial scale is at most this (metres).
  float max_scale = 0.0f;
  int sh_degree = 0;

  template <class V>
  void VisitFields(V&& v) {
    v("initial_opacity", initial_opacity);
    v("neighbours", neighbours);
    v("min_scale", min_scale);
    v("max_scale", max_scale);
    v("sh_degree", sh_degree);
  }
  // Errors name the options as `at` + field, their place in the configuration (default:
  // `mgso train`'s).
  void Validate(std::string_view at = "gaussians.") const;
};

// rgb in [0, 1]. The neighbours are searched among `positions` alone.
Gaussians GaussiansFromPoints(const std::vector<Vec3f>& positions, const std::vector<Vec3f>& rgb,
                              const InitializationOptions& options = {});

// √ of the mean squared distance of each point to its k nearest other points (k-d tree);
// points with no neighbour get `fallback`. With `query`, only for positions[query[i]] (the
// neighbours are still searched among all positions), in that order.
std::vector<float> NeighbourScales(const std::vector<Vec3f>& positions, int k, float fallback,
                                   const std::vector<int>* query = nullptr);

}  // namespace mgso::splat
