#include "mgso/splat/initialization.h"

#include <algorithm>
#include <cmath>

#include <nanoflann.hpp>

#include "mgso/util/error.h"
#include "mgso/util/options.h"

namespace mgso::splat {
namespace {

struct PointCloud {
  const std::vector<Vec3f>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return (*points)[i][static_cast<Eigen::Index>(dim)];
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox& /*box*/) const {
    return false;
  }
};
using PointTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointCloud>, PointCloud,
                                        3, std::uint32_t>;

}  // namespace

void InitializationOptions::Validate(std::string_view at) const {
  Require(initial_opacity > 0.0f && initial_opacity < 1.0f, at, "initial_opacity",
          "must be in (0, 1)");
  Require(neighbours >= 1, at, "neighbours", "must be at least 1");
  Require(min_scale > 0.0f, at, "min_scale", "must be positive");
  Require(max_scale >= 0.0f, at, "max_scale", "must be non-negative");
  Require(sh_degree >= 0 && sh_degree <= 3, at, "sh_degree", "must be in [0, 3]");
}

// GCC 12 reports a null dereference inside nanoflann's index construction (an inlined
// std::vector::resize), a known false positive of -Wnull-dereference.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif
std::vector<float> NeighbourScales(const std::vector<Vec3f>& positions, int k, float fallback,
                                   const std::vector<int>* query) {
  const std::size_t n = query != nullptr ? query->size() : positions.size();
  std::vector<float> scales(n, fallback);
  if (positions.size() < 2 || n == 0) return scales;
  const PointCloud cloud{&positions};
  PointTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  const auto wanted = static_cast<std::size_t>(std::min<std::size_t>(k + 1, positions.size()));
  std::vector<std::uint32_t> index(wanted);
  std::vector<float> distance2(wanted);
  for (std::size_t q = 0; q < n; ++q) {
    const auto self = static_cast<std::uint32_t>(query != nullptr ? (*query)[q] : q);
    const std::size_t found =
        tree.knnSearch(positions[self].data(), wanted, index.data(), distance2.data());
    double sum = 0.0;
    int count = 0;
    for (std::size_t j = 0; j < found && count < k; ++j) {
      if (index[j] == self) continue;  // the point itself
      sum += double{distance2[j]};
      ++count;
    }
    if (count > 0) scales[q] = static_cast<float>(std::sqrt(sum / count));
  }
  return scales;
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

Gaussians GaussiansFromPoints(const std::vector<Vec3f>& positions, const std::vector<Vec3f>& rgb,
                              const InitializationOptions& options) {
  options.Validate();
  if (positions.size() != rgb.size()) {
    throw InputError("Gaussian initialization", std::to_string(positions.size()) +
                                                    " positions but " + std::to_string(rgb.size()) +
                                                    " colours");
  }
  const int n = static_cast<int>(positions.size());
  Gaussians g = Gaussians::Zeros(n, options.sh_degree);
  std::vector<float> scales = NeighbourScales(positions, options.neighbours, options.min_scale);
  const float opacity_logit = std::log(options.initial_opacity / (1.0f - options.initial_opacity));
  for (int i = 0; i < n; ++i) {
    float s = std::max(scales[i], options.min_scale);
    if (options.max_scale > 0.0f) s = std::min(s, options.max_scale);
    for (int d = 0; d < 3; ++d) {
      g.position[3 * i + d] = positions[i][d];
      g.log_scale[3 * i + d] = std::log(s);
      g.color[3 * i + d] = (rgb[i][d] - 0.5f) / kShC0;
    }
    g.rotation[4 * i] = 1.0f;
    g.opacity_logit[i] = opacity_logit;
  }
  return g;
}

}  // namespace mgso::splat
