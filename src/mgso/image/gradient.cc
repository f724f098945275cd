#include "mgso/image/gradient.h"

namespace mgso {

ImageGradF ComputeGradients(const ImageF& image) {
  const int w = image.width();
  const int h = image.height();
  ImageGradF out(w, h);
  for (int y = 0; y < h; ++y) {
    const float* r = image.row(y);
    float* o = out.row(y);
    for (int x = 0; x < w; ++x) o[3 * x] = r[x];
    if (y == 0 || y == h - 1) continue;
    const float* up = image.row(y - 1);
    const float* down = image.row(y + 1);
    for (int x = 1; x < w - 1; ++x) {
      o[3 * x + 1] = 0.5f * (r[x + 1] - r[x - 1]);
      o[3 * x + 2] = 0.5f * (down[x] - up[x]);
    }
  }
  return out;
}

ImageF SquaredGradientMagnitude(const ImageGradF& gradients) {
  ImageF out(gradients.width(), gradients.height());
  const float* g = gradients.data();
  float* o = out.data();
  for (std::size_t i = 0; i < out.num_pixels(); ++i) {
    o[i] = g[3 * i + 1] * g[3 * i + 1] + g[3 * i + 2] * g[3 * i + 2];
  }
  return out;
}

}  // namespace mgso
