#include "mgso/splat/image_loss.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/util/error.h"
#include "mgso/util/random.h"
#include "mgso/util/thread_pool.h"

namespace mgso::splat {
namespace {

// ---------------------------------------------------------------------------------------
// Reference: direct 2-D correlation in double, written independently of image_loss.cc.

struct Shape {
  int width;
  int height;
  int channels;
  int size() const { return width * height * channels; }
};

std::vector<double> ReferenceWindow(int window, double sigma) {
  const int center = window / 2;
  std::vector<double> g(window);
  double sum = 0.0;
  for (int k = 0; k < window; ++k) {
    const double d = k - center;
    g[k] = std::exp(-d * d / (2.0 * sigma * sigma));
    sum += g[k];
  }
  for (double& v : g) v /= sum;
  return g;
}

// The SSIM map [H·W·C] with zero padding ("same" size), C1 = 0.01², C2 = 0.03².
std::vector<double> ReferenceSsimMap(const std::vector<double>& x, const std::vector<double>& y,
                                     Shape s, int window = 11, double sigma = 1.5) {
  const std::vector<double> g = ReferenceWindow(window, sigma);
  const int r = window / 2;
  const double c1 = 0.01 * 0.01;
  const double c2 = 0.03 * 0.03;
  std::vector<double> map(s.size());
  for (int py = 0; py < s.height; ++py) {
    for (int px = 0; px < s.width; ++px) {
      for (int ch = 0; ch < s.channels; ++ch) {
        double mx = 0, my = 0, xx = 0, yy = 0, xy = 0;
        for (int dy = -r; dy <= r; ++dy) {
          for (int dx = -r; dx <= r; ++dx) {
            const int qx = px + dx;
            const int qy = py + dy;
            if (qx < 0 || qy < 0 || qx >= s.width || qy >= s.height) continue;
            const double w = g[dy + r] * g[dx + r];
            const int q = (qy * s.width + qx) * s.channels + ch;
            mx += w * x[q];
            my += w * y[q];
            xx += w * x[q] * x[q];
            yy += w * y[q] * y[q];
            xy += w * x[q] * y[q];
          }
        }
        const double vx = xx - mx * mx;
        const double vy = yy - my * my;
        const double cxy = xy - mx * my;
        map[(py * s.width + px) * s.channels + ch] =
            (2 * mx * my + c1) * (2 * cxy + c2) / ((mx * mx + my * my + c1) * (vx + vy + c2));
      }
    }
  }
  return map;
}

double ReferenceSsim(const std::vector<double>& x, const std::vector<double>& y, Shape s,
                     int window = 11, double sigma = 1.5) {
  const std::vector<double> map = ReferenceSsimMap(x, y, s, window, sigma);
  double sum = 0.0;
  for (double v : map) sum += v;
  return sum / static_cast<double>(map.size());
}

// (1 − λ)·L1 + λ·(1 − SSIM), both weighted means with the per-pixel mask (empty: all 1).
double ReferenceLoss(const std::vector<double>& x, const std::vector<double>& y, Shape s,
                     double lambda, const std::vector<double>& mask = {}) {
  const std::vector<double> map = ReferenceSsimMap(x, y, s);
  double l1 = 0.0, ssim = 0.0, weight = 0.0;
  for (int i = 0; i < s.size(); ++i) {
    const double w = mask.empty() ? 1.0 : mask[i / s.channels];
    l1 += w * std::abs(x[i] - y[i]);
    ssim += w * map[i];
    weight += w;
  }
  return (1.0 - lambda) * l1 / weight + lambda * (1.0 - ssim / weight);
}

// ---------------------------------------------------------------------------------------
// Test images.

float Uniform(SplitMix64& rng) {
  return static_cast<float>(rng.Next() >> 40) * (1.0f / 16777216.0f);  // [0, 1)
}

std::vector<float> RandomImage(Shape s, std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<float> image(s.size());
  for (float& v : image) v = Uniform(rng);
  return image;
}

// A smooth random image (a few sinusoids per channel) in [0.1, 0.9]: SSIM's structure terms
// then dominate, unlike for white noise.
std::vector<float> SmoothImage(Shape s, std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<float> image(s.size());
  for (int c = 0; c < s.channels; ++c) {
    const float fx = 0.1f + 0.4f * Uniform(rng);
    const float fy = 0.1f + 0.4f * Uniform(rng);
    const float phase = 6.0f * Uniform(rng);
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        image[(y * s.width + x) * s.channels + c] =
            0.5f + 0.2f * std::sin(fx * x + phase) * std::cos(fy * y) + 0.1f * Uniform(rng);
      }
    }
  }
  return image;
}

// The image plus noise of amplitude `amplitude`, never closer than `gap` to it (so |r − t| is
// differentiable for finite differences of step ≪ gap).
std::vector<float> Perturbed(const std::vector<float>& image, float amplitude, float gap,
                             std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<float> out(image.size());
  for (std::size_t i = 0; i < image.size(); ++i) {
    const float u = 2.0f * Uniform(rng) - 1.0f;
    const float d = std::copysign(gap, u) + amplitude * u;
    out[i] = image[i] + d;
  }
  return out;
}

std::vector<double> ToDouble(const std::vector<float>& v) { return {v.begin(), v.end()}; }

// The value indices to check: every value of the first two and the last row and of the
// first and last column (all channels), plus `interior` random ones.
std::vector<int> CheckedIndices(Shape s, int interior, std::uint64_t seed) {
  std::vector<int> indices;
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      const bool border = y <= 1 || y == s.height - 1 || x == 0 || x == s.width - 1;
      if (!border) continue;
      for (int c = 0; c < s.channels; ++c) indices.push_back((y * s.width + x) * s.channels + c);
    }
  }
  SplitMix64 rng(seed);
  for (int k = 0; k < interior; ++k) indices.push_back(static_cast<int>(rng.Below(s.size())));
  return indices;
}

// Checks ImageLoss's gradient against central differences of ReferenceLoss (double).
void ExpectGradientMatches(Shape s, float lambda, const std::vector<float>& rendered,
                           const std::vector<float>& target, const std::vector<float>& mask) {
  ImageLossOptions options;
  options.ssim_weight = lambda;
  ImageLoss loss(options);
  std::vector<float> grad(s.size());
  const double value = loss.Evaluate(rendered.data(), target.data(), s.width, s.height, s.channels,
                                     grad.data(), mask.empty() ? nullptr : mask.data());

  std::vector<double> x = ToDouble(rendered);
  const std::vector<double> y = ToDouble(target);
  const std::vector<double> m = ToDouble(mask);
  const auto lambda_d = static_cast<double>(lambda);
  EXPECT_NEAR(value, ReferenceLoss(x, y, s, lambda_d, m), 1e-6);

  const double h = 1e-6;  // ≪ the 0.02 gap between rendered and target
  const std::vector<int> indices = CheckedIndices(s, 60, 99);
  std::vector<double> numeric;
  double scale = 0.0;
  for (int i : indices) {
    const double x0 = x[i];
    x[i] = x0 + h;
    const double plus = ReferenceLoss(x, y, s, lambda_d, m);
    x[i] = x0 - h;
    const double minus = ReferenceLoss(x, y, s, lambda_d, m);
    x[i] = x0;
    numeric.push_back((plus - minus) / (2 * h));
    scale = std::max(scale, std::abs(numeric.back()));
  }
  ASSERT_GT(scale, 0.0);
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const int i = indices[k];
    ASSERT_NEAR(grad[i], numeric[k], 2e-5 * scale)
        << "value " << i << " (x " << (i / s.channels) % s.width << ", y "
        << i / s.channels / s.width << ", c " << i % s.channels << ")";
  }
}

// ---------------------------------------------------------------------------------------

TEST(ImageLossOptions, DefaultsAreThoseOf3dgs) {
  const ImageLossOptions options;
  EXPECT_EQ(options.ssim_weight, 0.2f);
  EXPECT_EQ(options.window, 11);
  EXPECT_EQ(options.sigma, 1.5f);
  EXPECT_NO_THROW(options.Validate());
}

TEST(ImageLossOptions, ValidateNamesTheField) {
  auto expect_error = [](ImageLossOptions options, const std::string& field) {
    try {
      options.Validate();
      ADD_FAILURE() << "no error for " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("splat.loss." + field), std::string::npos) << e.what();
    }
  };
  ImageLossOptions o;
  o.ssim_weight = 1.5f;
  expect_error(o, "ssim_weight");
  o = {};
  o.ssim_weight = -0.1f;
  expect_error(o, "ssim_weight");
  o = {};
  o.window = 10;
  expect_error(o, "window");
  o = {};
  o.window = 0;
  expect_error(o, "window");
  o = {};
  o.sigma = 0.0f;
  expect_error(o, "sigma");
  o = {};
  o.sigma = 1.5f;
  o.window = 12;
  EXPECT_THROW(ImageLoss{o}, InputError);
}

TEST(ImageLossWindow, IsSymmetricNormalizedAndGaussian) {
  const std::vector<float> g = GaussianWindow(11, 1.5f);
  ASSERT_EQ(g.size(), 11u);
  double sum = 0.0;
  for (int k = 0; k < 11; ++k) {
    EXPECT_EQ(g[k], g[10 - k]) << k;  // exactly symmetric (OpenSplat's window is not)
    sum += static_cast<double>(g[k]);
    const double expected = std::exp(-(k - 5) * (k - 5) / 4.5);
    EXPECT_NEAR(g[k] / g[5], expected, 1e-6) << k;
  }
  EXPECT_NEAR(sum, 1.0, 1e-6);
  EXPECT_NEAR(g[5], 0.26601, 1e-5);  // 1 / Σ exp(−d²/4.5), d = −5 … 5
  EXPECT_EQ(GaussianWindow(1, 1.5f), std::vector<float>{1.0f});
}

TEST(Ssim, MatchesDirectConvolutionReference) {
  const Shape shapes[] = {{23, 17, 3}, {64, 48, 3}, {7, 5, 1}, {30, 12, 2}};
  std::uint64_t seed = 1;
  for (const Shape s : shapes) {
    for (const bool smooth : {false, true}) {
      const std::vector<float> a = smooth ? SmoothImage(s, seed) : RandomImage(s, seed);
      const std::vector<float> b =
          smooth ? Perturbed(a, 0.05f, 0.0f, seed + 7) : RandomImage(s, seed + 7);
      ++seed;
      const double ours = Ssim(a.data(), b.data(), s.width, s.height, s.channels);
      const std::vector<double> x = ToDouble(a);
      const std::vector<double> y = ToDouble(b);
      const double reference = ReferenceSsim(x, y, s);
      constexpr double kTolerance = 1e-6;  // observed errors are below 3e-7
      EXPECT_NEAR(ours, reference, kTolerance)
          << s.width << "x" << s.height << "x" << s.channels << (smooth ? " smooth" : " noise");
      if (s.width < 11 || s.height < 11) continue;
      // The tolerance tells off-by-one windows and a wrong σ apart (by a wide margin).
      EXPECT_GT(std::abs(ReferenceSsim(x, y, s, 9, 1.5) - reference), 50 * kTolerance);
      EXPECT_GT(std::abs(ReferenceSsim(x, y, s, 13, 1.5) - reference), 50 * kTolerance);
      EXPECT_GT(std::abs(ReferenceSsim(x, y, s, 11, 1.4) - reference), 50 * kTolerance);
    }
  }
}

TEST(Ssim, OtherWindowsMatchDirectConvolutionReference) {
  // Window 15 needs two filter passes per row, window 1 none but the centre.
  const Shape s{29, 21, 3};
  const std::vector<float> a = SmoothImage(s, 13);
  const std::vector<float> b = Perturbed(a, 0.1f, 0.0f, 14);
  const std::vector<double> x = ToDouble(a);
  const std::vector<double> y = ToDouble(b);
  for (const auto& [window, sigma] :
       {std::pair{1, 1.0f}, std::pair{3, 0.8f}, std::pair{7, 1.2f}, std::pair{15, 2.5f}}) {
    ImageLossOptions options;
    options.ssim_weight = 1.0f;
    options.window = window;
    options.sigma = sigma;
    ImageLoss loss(options);
    loss.Evaluate(a.data(), b.data(), s.width, s.height, s.channels, nullptr);
    EXPECT_NEAR(loss.last_terms().ssim, ReferenceSsim(x, y, s, window, static_cast<double>(sigma)),
                1e-6)
        << window;
  }
}

TEST(Ssim, OfIdenticalImagesIsOne) {
  const Shape s{41, 29, 3};
  const std::vector<float> a = RandomImage(s, 5);
  EXPECT_NEAR(Ssim(a.data(), a.data(), s.width, s.height, s.channels), 1.0, 1e-6);
  const std::vector<float> flat(s.size(), 0.5f);
  EXPECT_NEAR(Ssim(flat.data(), flat.data(), s.width, s.height, s.channels), 1.0, 1e-6);
  const std::vector<float> black(s.size(), 0.0f);
  EXPECT_NEAR(Ssim(black.data(), black.data(), s.width, s.height, s.channels), 1.0, 1e-6);
}

TEST(Ssim, IsSymmetricAndBelowOneForDifferentImages) {
  const Shape s{33, 21, 3};
  const std::vector<float> a = SmoothImage(s, 3);
  const std::vector<float> b = SmoothImage(s, 4);
  const double ab = Ssim(a.data(), b.data(), s.width, s.height, s.channels);
  const double ba = Ssim(b.data(), a.data(), s.width, s.height, s.channels);
  EXPECT_NEAR(ab, ba, 1e-6);
  EXPECT_LT(ab, 0.9);
}

TEST(Ssim, ChannelsAreIndependent) {
  const Shape s{26, 19, 3};
  const std::vector<float> a = SmoothImage(s, 11);
  const std::vector<float> b = Perturbed(a, 0.1f, 0.0f, 12);
  double mean = 0.0;
  for (int c = 0; c < 3; ++c) {
    std::vector<float> ac(s.width * s.height);
    std::vector<float> bc(ac.size());
    for (std::size_t p = 0; p < ac.size(); ++p) {
      ac[p] = a[3 * p + c];
      bc[p] = b[3 * p + c];
    }
    mean += Ssim(ac.data(), bc.data(), s.width, s.height, 1) / 3.0;
  }
  EXPECT_NEAR(Ssim(a.data(), b.data(), s.width, s.height, 3), mean, 1e-7);
}

TEST(ImageLoss, ValueAndTermsMatchReference) {
  const Shape s{23, 17, 3};
  const std::vector<float> a = SmoothImage(s, 21);
  const std::vector<float> b = Perturbed(a, 0.1f, 0.0f, 22);
  ImageLoss loss;
  const double value = loss.Evaluate(a.data(), b.data(), s.width, s.height, s.channels, nullptr);
  const std::vector<double> x = ToDouble(a);
  const std::vector<double> y = ToDouble(b);
  double l1 = 0.0;
  for (int i = 0; i < s.size(); ++i) l1 += std::abs(x[i] - y[i]) / s.size();
  const double ssim = ReferenceSsim(x, y, s);
  EXPECT_NEAR(loss.last_terms().l1, l1, 1e-7);
  EXPECT_NEAR(loss.last_terms().ssim, ssim, 1e-6);
  EXPECT_NEAR(value, 0.8 * l1 + 0.2 * (1.0 - ssim), 1e-6);
  EXPECT_EQ(value, loss.last_terms().loss);
}

TEST(ImageLoss, GradientMatchesFiniteDifferences) {
  const Shape s{23, 17, 3};
  const std::vector<float> rendered = SmoothImage(s, 31);
  const std::vector<float> target = Perturbed(rendered, 0.08f, 0.02f, 32);
  ExpectGradientMatches(s, 0.2f, rendered, target, {});
}

TEST(ImageLoss, GradientOfDssimAloneMatchesFiniteDifferences) {
  // λ = 1 leaves no L1 term to dilute an error in the SSIM gradient.
  const Shape s{19, 14, 2};
  const std::vector<float> rendered = SmoothImage(s, 41);
  const std::vector<float> target = RandomImage(s, 42);
  ExpectGradientMatches(s, 1.0f, rendered, target, {});
}

TEST(ImageLoss, GradientOnImageSmallerThanWindowMatchesFiniteDifferences) {
  const Shape s{6, 4, 1};
  const std::vector<float> rendered = RandomImage(s, 51);
  const std::vector<float> target = Perturbed(rendered, 0.2f, 0.02f, 52);
  ExpectGradientMatches(s, 0.5f, rendered, target, {});
}

TEST(ImageLoss, MaskedGradientMatchesFiniteDifferences) {
  const Shape s{23, 17, 3};
  const std::vector<float> rendered = SmoothImage(s, 61);
  const std::vector<float> target = Perturbed(rendered, 0.08f, 0.02f, 62);
  std::vector<float> mask = RandomImage({s.width, s.height, 1}, 63);
  for (int x = 0; x < 8; ++x) mask[5 * s.width + x] = 0.0f;  // a masked-out run
  ExpectGradientMatches(s, 0.2f, rendered, target, mask);
  ExpectGradientMatches(s, 1.0f, rendered, target, mask);
}

TEST(ImageLoss, MaskOfOnesChangesNothingAndEmptyMaskGivesZero) {
  const Shape s{20, 15, 3};
  const std::vector<float> a = SmoothImage(s, 71);
  const std::vector<float> b = Perturbed(a, 0.1f, 0.01f, 72);
  ImageLoss loss;
  std::vector<float> grad(s.size());
  std::vector<float> grad_masked(s.size());
  const double plain = loss.Evaluate(a.data(), b.data(), s.width, s.height, 3, grad.data());
  std::vector<float> mask(s.width * s.height, 1.0f);
  const double masked =
      loss.Evaluate(a.data(), b.data(), s.width, s.height, 3, grad_masked.data(), mask.data());
  EXPECT_NEAR(masked, plain, 1e-9);
  for (int i = 0; i < s.size(); ++i) ASSERT_NEAR(grad_masked[i], grad[i], 1e-10f) << i;

  std::fill(mask.begin(), mask.end(), 0.0f);
  EXPECT_EQ(loss.Evaluate(a.data(), b.data(), s.width, s.height, 3, grad.data(), mask.data()), 0.0);
  for (float g : grad) ASSERT_EQ(g, 0.0f);
  // And the next unmasked call is unaffected by the mask before.
  EXPECT_EQ(loss.Evaluate(a.data(), b.data(), s.width, s.height, 3, grad_masked.data()), plain);
}

TEST(ImageLoss, VanishesWithItsGradientAtTheTarget) {
  const Shape s{37, 23, 3};
  const std::vector<float> a = SmoothImage(s, 81);
  ImageLoss loss;
  std::vector<float> grad(s.size());
  EXPECT_NEAR(loss.Evaluate(a.data(), a.data(), s.width, s.height, 3, grad.data()), 0.0, 1e-7);
  // SSIM is stationary at x = y (its maximum) and sign(0) = 0; a typical gradient value at
  // a nearby image is ~1/N.
  const float typical = 1.0f / static_cast<float>(s.size());
  for (float g : grad) ASSERT_LT(std::abs(g), 1e-3f * typical);
}

TEST(ImageLoss, IsBitwiseDeterministicAcrossThreadCounts) {
  const Shape s{64, 37, 3};
  const std::vector<float> a = SmoothImage(s, 91);
  const std::vector<float> b = Perturbed(a, 0.1f, 0.0f, 92);
  const std::vector<float> mask = RandomImage({s.width, s.height, 1}, 93);
  for (const bool masked : {false, true}) {
    const float* m = masked ? mask.data() : nullptr;
    ImageLoss serial;
    std::vector<float> grad_serial(s.size());
    const double value =
        serial.Evaluate(a.data(), b.data(), s.width, s.height, 3, grad_serial.data(), m);
    for (int threads : {1, 2, 3, 5}) {
      ThreadPool pool(threads);
      ImageLoss loss(ImageLossOptions{}, &pool);
      std::vector<float> grad(s.size());
      for (int repeat = 0; repeat < 2; ++repeat) {  // cold, then warm buffers
        const double v = loss.Evaluate(a.data(), b.data(), s.width, s.height, 3, grad.data(), m);
        EXPECT_EQ(std::bit_cast<std::uint64_t>(v), std::bit_cast<std::uint64_t>(value))
            << threads << " threads";
        EXPECT_EQ(std::memcmp(grad.data(), grad_serial.data(), grad.size() * sizeof(float)), 0)
            << threads << " threads";
      }
    }
  }
}

TEST(ImageLoss, ReuseAcrossImageSizesMatchesFreshEvaluators) {
  const Shape big{48, 32, 3};
  const Shape small{17, 9, 1};
  const std::vector<float> a = SmoothImage(big, 101);
  const std::vector<float> b = Perturbed(a, 0.1f, 0.0f, 102);
  ThreadPool pool(2);
  ImageLoss reused(ImageLossOptions{}, &pool);
  std::vector<float> grad(big.size());
  std::vector<float> fresh_grad(big.size());
  for (const Shape s : {big, small, big}) {
    const double v =
        reused.Evaluate(a.data(), b.data(), s.width, s.height, s.channels, grad.data());
    ImageLoss fresh;
    const double f =
        fresh.Evaluate(a.data(), b.data(), s.width, s.height, s.channels, fresh_grad.data());
    EXPECT_EQ(v, f);
    for (int i = 0; i < s.size(); ++i) ASSERT_EQ(grad[i], fresh_grad[i]) << i;
  }
}

TEST(Psnr, OfKnownMse) {
  // Differences ±0.125 (exact in float): MSE = 1/64, PSNR = 10·log10(64).
  std::vector<float> a(300, 0.5f);
  std::vector<float> b(300);
  for (int i = 0; i < 300; ++i) b[i] = i % 2 ? 0.625f : 0.375f;
  EXPECT_NEAR(Psnr(a.data(), b.data(), 300), 10.0 * std::log10(64.0), 1e-12);
  // 8-bit range: differences of 16 → 20·log10(255/16).
  std::vector<float> c(300, 100.0f);
  std::vector<float> d(300, 116.0f);
  EXPECT_NEAR(Psnr(c.data(), d.data(), 300, 255.0), 20.0 * std::log10(255.0 / 16.0), 1e-12);
  // Halving the error adds 20·log10(2) ≈ 6.02 dB.
  for (float& v : b) v = 0.5f + (v - 0.5f) / 2;
  EXPECT_NEAR(Psnr(a.data(), b.data(), 300), 10.0 * std::log10(64.0) + 20.0 * std::log10(2.0),
              1e-12);
}

TEST(Psnr, OfIdenticalImagesIsCapped) {
  const std::vector<float> a = RandomImage({10, 10, 3}, 111);
  EXPECT_EQ(Psnr(a.data(), a.data(), 300), kMaxPsnr);
  std::vector<float> b = a;
  b[0] += 1e-3f;  // MSE ≈ 3e-9, PSNR ≈ 85 dB, below the cap
  EXPECT_LT(Psnr(a.data(), b.data(), 300), kMaxPsnr);
  EXPECT_GT(Psnr(a.data(), b.data(), 300), 80.0);
}

}  // namespace
}  // namespace mgso::splat
