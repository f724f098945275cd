#include "mgso/splat/covariance.h"

#include <cstddef>

#include "mgso/util/error.h"

namespace mgso::splat {

void ComputeCovariances(const Gaussians& gaussians, std::span<float> covariances) {
  const auto n = static_cast<std::size_t>(gaussians.size());
  MGSO_CHECK(covariances.size() == 6 * n,
             "covariances hold " << covariances.size() << " values for " << n << " Gaussians");
  for (std::size_t i = 0; i < n; ++i) {
    const Vec4f q = Eigen::Map<const Vec4f>(gaussians.rotation.data() + 4 * i);
    const Vec3f log_scale = Eigen::Map<const Vec3f>(gaussians.log_scale.data() + 3 * i);
    const std::array<float, 6> packed = PackSymmetric3(QuatScaleToCovariance(q, log_scale));
    for (std::size_t k = 0; k < 6; ++k) covariances[6 * i + k] = packed[k];
  }
}

}  // namespace mgso::splat
