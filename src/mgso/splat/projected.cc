#include "mgso/splat/projected.h"

#include <algorithm>
#include <cstddef>

namespace mgso::splat {

void ProjectedGaussians::Resize(int n) {
  const auto size = static_cast<std::size_t>(n);
  mean2d.resize(2 * size);
  conic.resize(3 * size);
  opacity.resize(size);
  rgb.resize(3 * size);
  depth.resize(size);
  radius.resize(2 * size);
}

void ProjectedGradients::Resize(int n) {
  const auto size = static_cast<std::size_t>(n);
  for (auto* v : {&mean2d, &abs_mean2d}) v->assign(2 * size, 0.0f);
  for (auto* v : {&conic, &rgb}) v->assign(3 * size, 0.0f);
  for (auto* v : {&opacity, &depth}) v->assign(size, 0.0f);
}

}  // namespace mgso::splat
