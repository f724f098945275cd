#include "mgso/synth/photometric_effects.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mgso/synth/renderer.h"

namespace mgso::synth {
namespace {

ImageRgbF Ramp(int w, int h) {
  ImageRgbF image(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) image(x, y, c) = static_cast<float>(x) / (w - 1);
    }
  }
  return image;
}

TEST(PhotometricCamera, CleanCameraIsTheLinearEightBitImage) {
  const PhotometricCamera camera({}, 64, 48, 31.5, 23.5, 10.0, 1);
  const ImageRgbF radiance = Ramp(64, 48);
  const ImageRgb8 a = camera.Expose(radiance, camera.ExposureMs(3.0), 7);
  const ImageRgb8 b = RadianceToRgb8(radiance);
  EXPECT_TRUE(std::equal(a.data(), a.data() + a.num_values(), b.data()));
  EXPECT_DOUBLE_EQ(camera.ExposureMs(0.0), PhotometricOptions{}.exposure_ms);
}

TEST(PhotometricCamera, ExposureVariesSmoothlyWithinItsRangeAndLoops) {
  PhotometricOptions options;
  options.exposure_changes = true;
  const double period = 10.0;
  const PhotometricCamera camera(options, 64, 48, 31.5, 23.5, period, 2);
  double lo = 1e9;
  double hi = 0.0;
  for (int i = 0; i <= 300; ++i) {
    const double e = camera.ExposureMs(i / 30.0);
    lo = std::min(lo, e);
    hi = std::max(hi, e);
    if (i > 0) {  // less than 5% from one frame to the next
      EXPECT_LT(std::abs(std::log(e / camera.ExposureMs((i - 1) / 30.0))), 0.05);
    }
  }
  EXPECT_GE(lo, options.exposure_ms * std::exp2(-options.exposure_range_stops) - 1e-9);
  EXPECT_LE(hi, options.exposure_ms + 1e-9);
  EXPECT_LT(lo / hi, 0.6);  // it really changes
  EXPECT_NEAR(camera.ExposureMs(0.0), camera.ExposureMs(period), 1e-9);
}

// DSO inverts the model: G(I) / V = 255 · (e / e_max) · L, up to quantization.
TEST(PhotometricCamera, InverseResponseAndVignetteUndoTheImageFormation) {
  PhotometricOptions options;
  options.response = true;
  options.vignette = true;
  options.exposure_changes = true;
  const PhotometricCamera camera(options, 64, 48, 31.5, 23.5, 10.0, 3);
  const std::vector<double> g = camera.InverseResponse();
  ASSERT_EQ(g.size(), 256u);
  EXPECT_DOUBLE_EQ(g.front(), 0.0);
  EXPECT_NEAR(g.back(), 255.0, 1e-9);
  for (int v = 1; v < 256; ++v) EXPECT_GT(g[v], g[v - 1]);

  const ImageRgbF radiance = Ramp(64, 48);
  const double exposure = camera.ExposureMs(4.2);
  const ImageRgb8 image = camera.Expose(radiance, exposure, 0);
  const double ratio = exposure / options.exposure_ms;
  for (int y = 0; y < 48; y += 5) {
    for (int x = 0; x < 64; x += 3) {
      const double irradiance = 255.0 * ratio * static_cast<double>(camera.vignette()(x, y)) *
                                static_cast<double>(radiance(x, y, 0));
      const int v = image(x, y, 0);
      // One quantization step of the response around the value.
      const double step = v < 255 ? g[v + 1] - g[v] : g[v] - g[v - 1];
      EXPECT_NEAR(g[v], irradiance, step) << x << " " << y;
    }
  }
}

TEST(PhotometricCamera, VignetteFallsFromTheCentreToTheCorners) {
  PhotometricOptions options;
  options.vignette = true;
  options.vignette_corner = 0.5;
  const PhotometricCamera camera(options, 65, 49, 32.0, 24.0, 10.0, 4);
  const ImageF& v = camera.vignette();
  EXPECT_FLOAT_EQ(v(32, 24), 1.0f);
  EXPECT_NEAR(v(0, 0), 0.5f, 1e-6);
  EXPECT_NEAR(v(64, 48), 0.5f, 1e-6);
  for (int x = 33; x <= 64; ++x) EXPECT_LT(v(x, 24), v(x - 1, 24));
  const ImageU16 file = camera.VignetteImage();
  EXPECT_EQ(file(32, 24), 65535);
  EXPECT_EQ(file(0, 0), 32768);  // round(65535 · 0.5)
}

TEST(PhotometricCamera, NoiseHasTheRequestedSigmaAndRepeatsPerFrame) {
  PhotometricOptions options;
  options.noise_sigma = 3.0;
  const PhotometricCamera camera(options, 128, 96, 63.5, 47.5, 10.0, 5);
  const ImageRgbF grey(128, 96, 0.5f);
  const ImageRgb8 a = camera.Expose(grey, options.exposure_ms, 10);
  const ImageRgb8 b = camera.Expose(grey, options.exposure_ms, 10);
  const ImageRgb8 c = camera.Expose(grey, options.exposure_ms, 11);
  EXPECT_TRUE(std::equal(a.data(), a.data() + a.num_values(), b.data()));
  EXPECT_FALSE(std::equal(a.data(), a.data() + a.num_values(), c.data()));
  double sum = 0.0;
  double sum2 = 0.0;
  for (std::size_t i = 0; i < a.num_values(); ++i) {
    const double d = a.data()[i] - 127.5;
    sum += d;
    sum2 += d * d;
  }
  const double n = static_cast<double>(a.num_values());
  EXPECT_NEAR(sum / n, 0.0, 0.1);
  // Rounding adds 1/12 of a level squared.
  EXPECT_NEAR(std::sqrt(sum2 / n - (sum / n) * (sum / n)), std::sqrt(9.0 + 1.0 / 12.0), 0.1);
}

TEST(PhotometricCamera, InvalidOptionsAreInputErrors) {
  PhotometricOptions options;
  options.vignette_corner = 0.0;
  EXPECT_THROW(options.Validate(), InputError);
  options = {};
  options.noise_sigma = -1.0;
  EXPECT_THROW(options.Validate(), InputError);
}

}  // namespace
}  // namespace mgso::synth
