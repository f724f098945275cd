#include "mgso/eval/image_metrics.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "mgso/splat/image_loss.h"  // kMaxPsnr
#include "mgso/util/error.h"

namespace mgso::eval {
namespace {

std::string SizeText(const ImageRgb8& image) {
  return std::to_string(image.width()) + "x" + std::to_string(image.height());
}

constexpr int kSsimWindow = 11;
constexpr double kSsimSigma = 1.5;
constexpr double kC1 = 0.01 * 0.01;
constexpr double kC2 = 0.03 * 0.03;

// g[k] ∝ exp(−(k − r)² / (2σ²)), normalized to sum 1 (3DGS's gaussian()).
std::vector<double> GaussianKernel() {
  std::vector<double> g(kSsimWindow);
  const int r = kSsimWindow / 2;
  double total = 0.0;
  for (int k = 0; k < kSsimWindow; ++k) {
    g[k] = std::exp(-static_cast<double>((k - r) * (k - r)) / (2.0 * kSsimSigma * kSsimSigma));
    total += g[k];
  }
  for (double& v : g) v /= total;
  return g;
}

// Per pixel of channel c: x, y, x², y², xy with intensities in [0, 1]. [H, W, 5]
void FillMoments(const ImageRgb8& a, const ImageRgb8& b, int c, double* maps) {
  for (int y = 0; y < a.height(); ++y) {
    for (int x = 0; x < a.width(); ++x) {
      const double va = a(x, y, c) / 255.0;
      const double vb = b(x, y, c) / 255.0;
      double* m = maps + 5 * (static_cast<std::size_t>(y) * a.width() + x);
      m[0] = va;
      m[1] = vb;
      m[2] = va * va;
      m[3] = vb * vb;
      m[4] = va * vb;
    }
  }
}

// The horizontal pass of the window, zero outside the image. [H, W, 5] → [H, W, 5]
void FilterRows(const double* maps, int w, int h, const std::vector<double>& g, int r,
                double* out) {
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      double m[5] = {0, 0, 0, 0, 0};
      for (int k = -r; k <= r; ++k) {
        if (x + k < 0 || x + k >= w) continue;
        const double* p = maps + 5 * (static_cast<std::size_t>(y) * w + x + k);
        for (int q = 0; q < 5; ++q) m[q] += g[k + r] * p[q];
      }
      for (int q = 0; q < 5; ++q) out[5 * (static_cast<std::size_t>(y) * w + x) + q] = m[q];
    }
  }
}

// S from the local means μx, μy and second moments E[x²], E[y²], E[xy] (Wang et al. eq. 13).
double SsimValue(const double m[5]) {
  const double sx = m[2] - m[0] * m[0];
  const double sy = m[3] - m[1] * m[1];
  const double sxy = m[4] - m[0] * m[1];
  return (2.0 * m[0] * m[1] + kC1) * (2.0 * sxy + kC2) /
         ((m[0] * m[0] + m[1] * m[1] + kC1) * (sx + sy + kC2));
}

}  // namespace

void RequireSameSize(const ImageRgb8& a, const ImageRgb8& b, const std::string& a_source,
                     const std::string& b_source) {
  if (a.empty() || b.empty()) {
    throw InputError(a.empty() ? a_source : b_source, "the image is empty");
  }
  if (!a.SameSize(b)) {
    throw InputError(a_source + " vs " + b_source,
                     "the images differ in size (" + SizeText(a) + " and " + SizeText(b) + ")");
  }
}

double Psnr(const ImageRgb8& a, const ImageRgb8& b, const std::string& a_source,
            const std::string& b_source) {
  RequireSameSize(a, b, a_source, b_source);
  std::uint64_t squared = 0;  // ≤ 255²·n: exact in 64 bits for any image that fits in memory
  for (std::size_t k = 0; k < a.num_values(); ++k) {
    const int d = static_cast<int>(a.data()[k]) - static_cast<int>(b.data()[k]);
    squared += static_cast<std::uint64_t>(d * d);
  }
  if (squared == 0) return splat::kMaxPsnr;
  // 10·log10(255²·n / Σd²): the one rounding is in the final log.
  const double n = static_cast<double>(a.num_values());
  return 10.0 * std::log10(255.0 * 255.0 * n / static_cast<double>(squared));
}

double Ssim(const ImageRgb8& a, const ImageRgb8& b, const std::string& a_source,
            const std::string& b_source) {
  RequireSameSize(a, b, a_source, b_source);
  const int w = a.width();
  const int h = a.height();
  const std::vector<double> g = GaussianKernel();
  const int r = kSsimWindow / 2;
  double sum = 0.0;
  std::vector<double> maps(5 * static_cast<std::size_t>(w) * h);
  std::vector<double> rows(maps.size());
  for (int c = 0; c < 3; ++c) {
    FillMoments(a, b, c, maps.data());
    // Separable filtering; zero padding makes the 2-D window sum exactly the two passes.
    FilterRows(maps.data(), w, h, g, r, rows.data());
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        double m[5] = {0, 0, 0, 0, 0};
        for (int k = -r; k <= r; ++k) {
          if (y + k < 0 || y + k >= h) continue;
          const double* p = rows.data() + 5 * (static_cast<std::size_t>(y + k) * w + x);
          for (int q = 0; q < 5; ++q) m[q] += g[k + r] * p[q];
        }
        sum += SsimValue(m);
      }
    }
  }
  return sum / (3.0 * w * h);
}

ImageF AbsoluteErrorMap(const ImageRgb8& a, const ImageRgb8& b) {
  RequireSameSize(a, b, "image a", "image b");
  ImageF map(a.width(), a.height());
  for (int y = 0; y < a.height(); ++y) {
    for (int x = 0; x < a.width(); ++x) {
      int sum = 0;
      for (int c = 0; c < 3; ++c) sum += std::abs(int{a(x, y, c)} - int{b(x, y, c)});
      map(x, y) = static_cast<float>(sum) / (3.0f * 255.0f);
    }
  }
  return map;
}

}  // namespace mgso::eval
