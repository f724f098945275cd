#include "mgso/synth/photometric_effects.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mgso/synth/random.h"
#include "mgso/util/options.h"

namespace mgso::synth {
namespace {

// The sRGB transfer curve (IEC 61966-2-1): a linear toe and a 1/2.4 power, the response of
// most consumer cameras' JPEG output.
double SrgbEncode(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
}
double SrgbDecode(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

constexpr int kResponseTableSize = 4096;

}  // namespace

void PhotometricOptions::Validate() const {
  Require(exposure_ms > 0.0, "photometric.exposure_ms", "must be positive");
  Require(exposure_range_stops >= 0.0 && exposure_range_stops <= 8.0,
          "photometric.exposure_range_stops", "must be in [0, 8]");
  Require(vignette_corner > 0.0 && vignette_corner <= 1.0, "photometric.vignette_corner",
          "must be in (0, 1]");
  Require(noise_sigma >= 0.0 && noise_sigma <= 64.0, "photometric.noise_sigma",
          "must be in [0, 64] (8-bit levels)");
  Require(motion_blur_samples >= 1 && motion_blur_samples <= 64, "photometric.motion_blur_samples",
          "must be in [1, 64]");
}

PhotometricCamera::PhotometricCamera(const PhotometricOptions& options, int width, int height,
                                     double cx, double cy, double period_s, std::uint64_t seed)
    : options_(options), vignette_(width, height, 1.0f), seed_(seed) {
  options_.Validate();
  if (options_.vignette) {
    // Radius to the farthest pixel centre; V = 1 − (1 − corner)(0.6 ρ² + 0.4 ρ⁴) falls
    // monotonically from 1 at the principal point to `corner` there, like a lens's cos⁴-ish
    // falloff.
    const double rx = std::max(cx, width - 1.0 - cx);
    const double ry = std::max(cy, height - 1.0 - cy);
    const double r_corner2 = rx * rx + ry * ry;
    const double loss = 1.0 - options_.vignette_corner;
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        const double rho2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / r_corner2;
        vignette_(x, y) = static_cast<float>(1.0 - loss * (0.6 * rho2 + 0.4 * rho2 * rho2));
      }
    }
  }
  // A few slow components (0.08-0.3 Hz): auto-exposure drifts over seconds, not frames. In
  // sequences long enough they are snapped to harmonics of the period, so the exposure loops
  // with the trajectory.
  Rng rng = Rng(seed).Fork(0xe7905e);
  for (int i = 0; i < 3; ++i) {
    double hz = rng.Uniform(0.08, 0.3);
    if (hz * period_s >= 1.0) hz = std::round(hz * period_s) / period_s;
    exposure_hz_.push_back(hz);
    exposure_amplitude_.push_back(rng.Uniform(0.4, 1.0));
    exposure_phase_.push_back(rng.Uniform(0.0, 2.0 * std::numbers::pi));
  }
  double peak = 0.0;
  const double span = std::max(period_s, 20.0);
  for (int i = 0; i < 4000; ++i) peak = std::max(peak, std::abs(ExposureSignal(span * i / 4000.0)));
  exposure_norm_ = peak > 0.0 ? peak : 1.0;
}

double PhotometricCamera::ExposureSignal(double t) const {
  double s = 0.0;
  for (std::size_t k = 0; k < exposure_hz_.size(); ++k) {
    s += exposure_amplitude_[k] *
         std::sin(2.0 * std::numbers::pi * exposure_hz_[k] * t + exposure_phase_[k]);
  }
  return s;
}

double PhotometricCamera::ExposureMs(double t) const {
  if (!options_.exposure_changes) return options_.exposure_ms;
  const double s = std::clamp(ExposureSignal(t) / exposure_norm_, -1.0, 1.0);
  return options_.exposure_ms * std::exp2(-options_.exposure_range_stops * 0.5 * (1.0 - s));
}

double PhotometricCamera::Response(double x) const {
  return options_.response ? SrgbEncode(x) : std::clamp(x, 0.0, 1.0);
}

std::vector<double> PhotometricCamera::InverseResponse() const {
  std::vector<double> g(256);
  for (int v = 0; v < 256; ++v) {
    g[v] = options_.response ? 255.0 * SrgbDecode(v / 255.0) : static_cast<double>(v);
  }
  return g;
}

ImageU16 PhotometricCamera::VignetteImage() const {
  ImageU16 out(vignette_.width(), vignette_.height());
  for (int y = 0; y < out.height(); ++y) {
    for (int x = 0; x < out.width(); ++x) {
      out(x, y) = static_cast<std::uint16_t>(
          std::lround(65535.0f * std::clamp(vignette_(x, y), 0.0f, 1.0f)));
    }
  }
  return out;
}

ImageRgb8 PhotometricCamera::Expose(const ImageRgbF& radiance, double exposure_ms,
                                    int frame_index) const {
  const int w = radiance.width();
  const int h = radiance.height();
  MGSO_CHECK(vignette_.SameSize(radiance), "radiance size does not match the camera");
  std::vector<float> table;
  if (options_.response) {
    // f sampled finely enough that linear interpolation is exact to 1e-4 of full scale.
    table.resize(kResponseTableSize + 1);
    for (int i = 0; i <= kResponseTableSize; ++i) {
      table[i] = static_cast<float>(SrgbEncode(static_cast<double>(i) / kResponseTableSize));
    }
  }
  const float gain = static_cast<float>(exposure_ms / options_.exposure_ms);
  const float sigma = static_cast<float>(options_.noise_sigma);
  ImageRgb8 out(w, h);
  for (int y = 0; y < h; ++y) {
    Rng rng(HashCombine(HashCombine(seed_, static_cast<std::uint64_t>(frame_index)),
                        static_cast<std::uint64_t>(y)));
    for (int x = 0; x < w; ++x) {
      const float v = gain * vignette_(x, y);
      for (int c = 0; c < 3; ++c) {
        float value = std::clamp(v * radiance(x, y, c), 0.0f, 1.0f);
        if (options_.response) {
          const float p = value * kResponseTableSize;
          const int i = std::min(static_cast<int>(p), kResponseTableSize - 1);
          value = table[i] + (p - static_cast<float>(i)) * (table[i + 1] - table[i]);
        }
        float level = 255.0f * value;
        if (sigma > 0.0f) level += sigma * static_cast<float>(rng.Normal());
        out(x, y, c) = static_cast<std::uint8_t>(std::lround(std::clamp(level, 0.0f, 255.0f)));
      }
    }
  }
  return out;
}

}  // namespace mgso::synth
