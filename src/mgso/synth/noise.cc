#include "mgso/synth/noise.h"

#include <array>
#include <cmath>

#include "mgso/synth/random.h"

namespace mgso::synth {
namespace {

// 16 evenly spaced unit gradients: enough directions that the lattice does not show.
struct GradientTable {
  std::array<float, 16> x;
  std::array<float, 16> y;
  GradientTable() {
    for (int i = 0; i < 16; ++i) {
      const double a = (i + 0.5) * 2.0 * 3.14159265358979323846 / 16.0;
      x[i] = static_cast<float>(std::cos(a));
      y[i] = static_cast<float>(std::sin(a));
    }
  }
};
const GradientTable kGradients;

inline int WrapIndex(int i, int period) {
  const int r = i % period;
  return r < 0 ? r + period : r;
}

inline float Fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

}  // namespace

TileableNoise::TileableNoise(std::uint64_t seed)
    : seed_(static_cast<std::uint32_t>(Mix64(seed) >> 32)) {}

float TileableNoise::operator()(double x, double y, int period_x, int period_y, int layer) const {
  const double x_floor = std::floor(x);
  const double y_floor = std::floor(y);
  const float fx = static_cast<float>(x - x_floor);
  const float fy = static_cast<float>(y - y_floor);
  const int ix0 = WrapIndex(static_cast<int>(x_floor), period_x);
  const int iy0 = WrapIndex(static_cast<int>(y_floor), period_y);
  const int ix1 = ix0 + 1 == period_x ? 0 : ix0 + 1;
  const int iy1 = iy0 + 1 == period_y ? 0 : iy0 + 1;
  const std::uint32_t base =
      Hash32(seed_ ^ Hash32(static_cast<std::uint32_t>(layer) + 0x68e31da4U));
  const std::uint32_t row0 = Hash32(base + static_cast<std::uint32_t>(iy0));
  const std::uint32_t row1 = Hash32(base + static_cast<std::uint32_t>(iy1));
  auto dot = [&](std::uint32_t row, int ix, float dx, float dy) {
    const std::uint32_t h = Hash32(row ^ (static_cast<std::uint32_t>(ix) * 0x9e3779b9U)) & 15U;
    return kGradients.x[h] * dx + kGradients.y[h] * dy;
  };
  const float n00 = dot(row0, ix0, fx, fy);
  const float n10 = dot(row0, ix1, fx - 1.0f, fy);
  const float n01 = dot(row1, ix0, fx, fy - 1.0f);
  const float n11 = dot(row1, ix1, fx - 1.0f, fy - 1.0f);
  const float u = Fade(fx);
  const float v = Fade(fy);
  const float a = n00 + u * (n10 - n00);
  const float b = n01 + u * (n11 - n01);
  // Unit gradients give values in about [-0.71, 0.71]; scale to about [-1, 1].
  return 1.41f * (a + v * (b - a));
}

float FractalNoise(const TileableNoise& noise, double fx, double fy,
                   const FractalNoiseParams& params) {
  float sum = 0.0f;
  float amplitude = 1.0f;
  float norm = 0.0f;
  int cells_x = params.cells_x;
  int cells_y = params.cells_y;
  for (int octave = 0; octave < params.octaves; ++octave) {
    sum +=
        amplitude * noise(fx * cells_x, fy * cells_y, cells_x, cells_y, params.layer * 64 + octave);
    norm += amplitude * amplitude;
    amplitude *= params.gain;
    cells_x *= 2;
    cells_y *= 2;
  }
  // Each octave has a standard deviation of about 1/3 (measured), and independent octaves
  // add in variance.
  return norm > 0.0f ? sum / std::sqrt(norm) : 0.0f;
}

}  // namespace mgso::synth
