#include "mgso/image/convert.h"

#include <algorithm>
#include <cmath>

namespace mgso {
namespace {

inline std::uint8_t ClampToByte(float v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

}  // namespace

ImageF RgbToGray(const ImageRgb8& rgb) {
  ImageF gray(rgb.width(), rgb.height());
  const std::uint8_t* in = rgb.data();
  float* out = gray.data();
  const std::size_t n = rgb.num_pixels();
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = 0.299f * in[3 * i] + 0.587f * in[3 * i + 1] + 0.114f * in[3 * i + 2];
  }
  return gray;
}

ImageF ToFloat(const ImageU8& image) {
  ImageF out(image.width(), image.height());
  for (std::size_t i = 0; i < image.num_values(); ++i) out.data()[i] = image.data()[i];
  return out;
}

ImageRgbF ToFloatRgb(const ImageRgb8& rgb, float scale) {
  ImageRgbF out(rgb.width(), rgb.height());
  for (std::size_t i = 0; i < rgb.num_values(); ++i) out.data()[i] = scale * rgb.data()[i];
  return out;
}

ImageRgb8 GrayToRgb(const ImageU8& gray) {
  ImageRgb8 out(gray.width(), gray.height());
  for (std::size_t i = 0; i < gray.num_pixels(); ++i) {
    out.data()[3 * i] = out.data()[3 * i + 1] = out.data()[3 * i + 2] = gray.data()[i];
  }
  return out;
}

ImageRgb8 ToRgb8(const ImageRgbF& rgb, float scale) {
  ImageRgb8 out(rgb.width(), rgb.height());
  for (std::size_t i = 0; i < rgb.num_values(); ++i) {
    out.data()[i] = ClampToByte(scale * rgb.data()[i]);
  }
  return out;
}

ImageU8 ToU8(const ImageF& image, float scale) {
  ImageU8 out(image.width(), image.height());
  for (std::size_t i = 0; i < image.num_values(); ++i) {
    out.data()[i] = ClampToByte(scale * image.data()[i]);
  }
  return out;
}

}  // namespace mgso
