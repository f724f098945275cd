#include "mgso/eval/image_metrics.h"

#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "mgso/splat/image_loss.h"
#include "mgso/util/error.h"

namespace mgso::eval {
namespace {

ImageRgb8 Constant(int w, int h, std::uint8_t v) { return ImageRgb8(w, h, v); }

ImageRgb8 RandomImage(int w, int h, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 255);
  ImageRgb8 image(w, h);
  for (std::size_t k = 0; k < image.num_values(); ++k)
    image.data()[k] = static_cast<std::uint8_t>(u(rng));
  return image;
}

// A smooth image with texture, and a distorted copy (blur-like shift, noise, contrast).
ImageRgb8 Smooth(int w, int h, double phase) {
  ImageRgb8 image(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        const double v = 128 + 100 * std::sin(0.21 * x + phase + c) * std::cos(0.17 * y - c);
        image(x, y, c) = static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
      }
    }
  }
  return image;
}

// The 3DGS SSIM written out directly in double: for every pixel and channel, the 11×11
// Gaussian-weighted (σ = 1.5, normalized 1-D window, outer product) local statistics with
// zero padding, S = (2μxμy + C1)(2σxy + C2) / ((μx² + μy² + C1)(σx² + σy² + C2)), averaged.
double PlainSsim(const ImageRgb8& a, const ImageRgb8& b) {
  const int r = 5;
  double g[11];
  double total = 0.0;
  for (int k = 0; k < 11; ++k) {
    g[k] = std::exp(-(k - r) * (k - r) / (2.0 * 1.5 * 1.5));
    total += g[k];
  }
  for (double& v : g) v /= total;
  const double c1 = 0.01 * 0.01;
  const double c2 = 0.03 * 0.03;
  double sum = 0.0;
  for (int c = 0; c < 3; ++c) {
    for (int y = 0; y < a.height(); ++y) {
      for (int x = 0; x < a.width(); ++x) {
        double mx = 0, my = 0, xx = 0, yy = 0, xy = 0;
        for (int dy = -r; dy <= r; ++dy) {
          for (int dx = -r; dx <= r; ++dx) {
            if (!a.InBounds(x + dx, y + dy)) continue;  // zero padding
            const double w = g[dy + r] * g[dx + r];
            const double va = a(x + dx, y + dy, c) / 255.0;
            const double vb = b(x + dx, y + dy, c) / 255.0;
            mx += w * va;
            my += w * vb;
            xx += w * va * va;
            yy += w * vb * vb;
            xy += w * va * vb;
          }
        }
        const double sx = xx - mx * mx;
        const double sy = yy - my * my;
        const double sxy = xy - mx * my;
        sum += (2 * mx * my + c1) * (2 * sxy + c2) / ((mx * mx + my * my + c1) * (sx + sy + c2));
      }
    }
  }
  return sum / (3.0 * a.width() * a.height());
}

TEST(Psnr, ExactForKnownImages) {
  // 3 of 300 values off by 255: MSE = 0.01, PSNR = 20 dB exactly.
  const ImageRgb8 a = Constant(10, 10, 0);
  ImageRgb8 b = a;
  b(0, 0, 0) = 255;
  b(5, 5, 1) = 255;
  b(9, 9, 2) = 255;
  EXPECT_DOUBLE_EQ(Psnr(a, b), 20.0);
  // Every value off by 255: MSE = 1, 0 dB.
  EXPECT_DOUBLE_EQ(Psnr(Constant(4, 3, 0), Constant(4, 3, 255)), 0.0);
  // Every value off by 1: 20·log10(255) = 48.1308... dB.
  EXPECT_DOUBLE_EQ(Psnr(Constant(7, 5, 100), Constant(7, 5, 101)), 20.0 * std::log10(255.0));
  // Identical images: the 100 dB cap, not +∞.
  EXPECT_DOUBLE_EQ(Psnr(a, a), 100.0);
  // Symmetric.
  const ImageRgb8 r1 = RandomImage(13, 11, 1);
  const ImageRgb8 r2 = RandomImage(13, 11, 2);
  EXPECT_DOUBLE_EQ(Psnr(r1, r2), Psnr(r2, r1));
}

TEST(Ssim, AgreesWithPlainDoubleReference) {
  struct Case {
    ImageRgb8 a;
    ImageRgb8 b;
  };
  std::vector<Case> cases;
  cases.push_back({Smooth(37, 29, 0.0), Smooth(37, 29, 0.3)});
  cases.push_back({RandomImage(33, 21, 4), RandomImage(33, 21, 5)});
  ImageRgb8 noisy = Smooth(48, 40, 1.0);
  const ImageRgb8 noise = RandomImage(48, 40, 9);
  for (std::size_t k = 0; k < noisy.num_values(); ++k) {
    noisy.data()[k] = static_cast<std::uint8_t>(
        std::clamp(noisy.data()[k] + (noise.data()[k] - 128) / 8, 0, 255));
  }
  cases.push_back({Smooth(48, 40, 1.0), noisy});
  cases.push_back({Constant(20, 16, 30), Constant(20, 16, 200)});
  for (const Case& c : cases) {
    const double reference = PlainSsim(c.a, c.b);
    // The bar is 1e-6; double precision does far better.
    EXPECT_NEAR(Ssim(c.a, c.b), reference, 1e-10);
    EXPECT_NEAR(Ssim(c.b, c.a), reference, 1e-10);
    EXPECT_LT(reference, 0.999);
    // The training loss's float SSIM measures the same thing, to float rounding.
    std::vector<float> fa(c.a.num_values());
    std::vector<float> fb(c.b.num_values());
    for (std::size_t k = 0; k < fa.size(); ++k) {
      fa[k] = c.a.data()[k] / 255.0f;
      fb[k] = c.b.data()[k] / 255.0f;
    }
    EXPECT_NEAR(splat::Ssim(fa.data(), fb.data(), c.a.width(), c.a.height(), 3), reference, 5e-5);
  }
  EXPECT_NEAR(Ssim(cases[0].a, cases[0].a), 1.0, 1e-6);
}

TEST(ImageMetrics, DifferentSizesAreAnErrorNamingBoth) {
  const ImageRgb8 a = Constant(10, 8, 0);
  const ImageRgb8 b = Constant(8, 10, 0);
  for (const auto& metric :
       std::vector<std::function<void()>>{[&] { Psnr(a, b, "render.png", "frame.png"); },
                                          [&] { Ssim(a, b, "render.png", "frame.png"); }}) {
    try {
      metric();
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("render.png vs frame.png"), std::string::npos) << m;
      EXPECT_NE(m.find("10x8 and 8x10"), std::string::npos) << m;
    }
  }
  EXPECT_THROW(Psnr(ImageRgb8(), ImageRgb8()), InputError);
}

TEST(AbsoluteErrorMap, MeanOverChannels) {
  ImageRgb8 a = Constant(2, 1, 0);
  ImageRgb8 b = a;
  b(1, 0, 0) = 255;
  b(1, 0, 1) = 255;
  const ImageF map = AbsoluteErrorMap(a, b);
  EXPECT_FLOAT_EQ(map(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(map(1, 0), 2.0f / 3.0f);
}

}  // namespace
}  // namespace mgso::eval
