#pragma once
// Bilinear sampling. Callers check bounds first (InsideForBilinear): the hot loops of
// tracking and BA sample millions of times per frame and must not branch on the border.

#include <cmath>

#include "mgso/image/image.h"

namespace mgso {

// True when (x, y) has all four bilinear neighbours inside a width×height image.
inline bool InsideForBilinear(float x, float y, int width, int height) {
  return x >= 0.0f && y >= 0.0f && x < static_cast<float>(width - 1) &&
         y < static_cast<float>(height - 1);
}

// Value of the bilinear surface at (x, y), all channels; out[C].
template <typename T, int C>
inline void SampleBilinear(const Image<T, C>& image, float x, float y, float* out) {
  const int ix = static_cast<int>(x);
  const int iy = static_cast<int>(y);
  const float dx = x - static_cast<float>(ix);
  const float dy = y - static_cast<float>(iy);
  const T* p00 = image.row(iy) + ix * C;
  const T* p10 = p00 + C;
  const T* p01 = p00 + static_cast<std::ptrdiff_t>(image.width()) * C;
  const T* p11 = p01 + C;
  const float w00 = (1 - dx) * (1 - dy);
  const float w10 = dx * (1 - dy);
  const float w01 = (1 - dx) * dy;
  const float w11 = dx * dy;
  for (int c = 0; c < C; ++c) {
    out[c] = w00 * static_cast<float>(p00[c]) + w10 * static_cast<float>(p10[c]) +
             w01 * static_cast<float>(p01[c]) + w11 * static_cast<float>(p11[c]);
  }
}

inline float SampleBilinear(const ImageF& image, float x, float y) {
  float value;
  SampleBilinear(image, x, y, &value);
  return value;
}

// Value and the exact derivatives of the bilinear surface at (x, y) (piecewise linear, so
// the derivative along x is the difference of the two row interpolations).
inline float SampleBilinearWithDerivative(const ImageF& image, float x, float y, float* d_dx,
                                          float* d_dy) {
  const int ix = static_cast<int>(x);
  const int iy = static_cast<int>(y);
  const float dx = x - static_cast<float>(ix);
  const float dy = y - static_cast<float>(iy);
  const float* p0 = image.row(iy) + ix;
  const float* p1 = p0 + image.width();
  const float top = p0[0] + dx * (p0[1] - p0[0]);
  const float bottom = p1[0] + dx * (p1[1] - p1[0]);
  *d_dx = (1 - dy) * (p0[1] - p0[0]) + dy * (p1[1] - p1[0]);
  *d_dy = bottom - top;
  return top + dy * (bottom - top);
}

}  // namespace mgso
