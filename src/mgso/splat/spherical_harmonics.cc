#include "mgso/splat/spherical_harmonics.h"

#include <cstddef>

#include "mgso/util/error.h"

namespace mgso::splat {

void ComputeViewColors(const Gaussians& gaussians, const Vec3f& camera_centre,
                       std::span<float> rgb) {
  const int degree = gaussians.sh_degree;
  MGSO_CHECK(degree >= 0 && degree <= kMaxShDegree, "SH degree " << degree << " is not in 0..3");
  const auto n = static_cast<std::size_t>(gaussians.size());
  MGSO_CHECK(rgb.size() == 3 * n,
             "rgb holds " << rgb.size() << " values for " << n << " Gaussians");
  const auto row = static_cast<std::size_t>(3 * ShRestCoefficients(degree));
  for (std::size_t i = 0; i < n; ++i) {
    Vec3f dir = Vec3f::Zero();
    if (degree > 0) {
      dir = ViewDirection(Vec3f(Eigen::Map<const Vec3f>(gaussians.position.data() + 3 * i)),
                          camera_centre);
    }
    const float* sh_rest = degree > 0 ? gaussians.sh_rest.data() + row * i : nullptr;
    const Vec3f color = ShColor(degree, dir, gaussians.color.data() + 3 * i, sh_rest);
    for (std::size_t ch = 0; ch < 3; ++ch) rgb[3 * i + ch] = color[static_cast<Eigen::Index>(ch)];
  }
}

}  // namespace mgso::splat
