#include "mgso/image/pyramid.h"

#include <algorithm>

namespace mgso {

int NumPyramidLevels(int width, int height, int max_levels, int min_pixels) {
  int levels = 1;
  while (width % 2 == 0 && height % 2 == 0 && width * height > min_pixels && levels < max_levels) {
    width /= 2;
    height /= 2;
    ++levels;
  }
  return levels;
}

ImageF Downsample2x2Mean(const ImageF& image) {
  const int w = image.width() / 2;
  const int h = image.height() / 2;
  ImageF out(w, h);
  for (int y = 0; y < h; ++y) {
    const float* r0 = image.row(2 * y);
    const float* r1 = image.row(2 * y + 1);
    float* o = out.row(y);
    for (int x = 0; x < w; ++x) {
      o[x] = 0.25f * (r0[2 * x] + r0[2 * x + 1] + r1[2 * x] + r1[2 * x + 1]);
    }
  }
  return out;
}

std::vector<ImageF> BuildMeanPyramid(const ImageF& image, int num_levels) {
  MGSO_CHECK(num_levels >= 1, "num_levels must be >= 1");
  std::vector<ImageF> levels;
  levels.reserve(num_levels);
  levels.push_back(image);
  for (int l = 1; l < num_levels; ++l) levels.push_back(Downsample2x2Mean(levels.back()));
  return levels;
}

template <int C>
Image<float, C> DownsampleGaussian(const Image<float, C>& image) {
  const int w_in = image.width();
  const int h_in = image.height();
  const int w = w_in / 2;
  const int h = h_in / 2;
  // out(x) = (in(2x−1) + 3 in(2x) + 3 in(2x+1) + in(2x+2)) / 8 per axis, edges clamped.
  // Horizontal pass into a (w × h_in) buffer, then vertical.
  Image<float, C> horizontal(w, h_in);
  for (int y = 0; y < h_in; ++y) {
    const float* in = image.row(y);
    float* out = horizontal.row(y);
    for (int x = 0; x < w; ++x) {
      const int xm = std::max(2 * x - 1, 0);
      const int x0 = 2 * x;
      const int x1 = 2 * x + 1;
      const int xp = std::min(2 * x + 2, w_in - 1);
      for (int c = 0; c < C; ++c) {
        out[x * C + c] =
            0.125f * (in[xm * C + c] + in[xp * C + c]) + 0.375f * (in[x0 * C + c] + in[x1 * C + c]);
      }
    }
  }
  Image<float, C> out(w, h);
  for (int y = 0; y < h; ++y) {
    const float* rm = horizontal.row(std::max(2 * y - 1, 0));
    const float* r0 = horizontal.row(2 * y);
    const float* r1 = horizontal.row(2 * y + 1);
    const float* rp = horizontal.row(std::min(2 * y + 2, h_in - 1));
    float* o = out.row(y);
    for (int i = 0; i < w * C; ++i) {
      o[i] = 0.125f * (rm[i] + rp[i]) + 0.375f * (r0[i] + r1[i]);
    }
  }
  return out;
}

template <int C>
std::vector<Image<float, C>> BuildGaussianPyramid(const Image<float, C>& image, int num_levels) {
  MGSO_CHECK(num_levels >= 1, "num_levels must be >= 1");
  std::vector<Image<float, C>> levels;
  levels.reserve(num_levels);
  levels.push_back(image);
  for (int l = 1; l < num_levels; ++l) levels.push_back(DownsampleGaussian(levels.back()));
  return levels;
}

template ImageF DownsampleGaussian<1>(const ImageF&);
template ImageRgbF DownsampleGaussian<3>(const ImageRgbF&);
template std::vector<ImageF> BuildGaussianPyramid<1>(const ImageF&, int);
template std::vector<ImageRgbF> BuildGaussianPyramid<3>(const ImageRgbF&, int);

}  // namespace mgso
