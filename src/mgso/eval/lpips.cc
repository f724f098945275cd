#include "mgso/eval/lpips.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "mgso/image/convert.h"
#include "mgso/util/error.h"
#include "mgso/util/options.h"
#include "mgso/util/thread_pool.h"

namespace mgso::eval {
namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Kind = LpipsLayerSpec::Kind;

// LPIPS's ScalingLayer constants (lpips/pretrained_networks.py, lpipsPyTorch's z_score).
constexpr float kShift[3] = {-0.030f, -0.088f, -0.188f};
constexpr float kScale[3] = {0.458f, 0.448f, 0.450f};
// normalize_tensor's epsilon.
constexpr float kNormEpsilon = 1e-10f;
// im2col buffer per band: at most this many floats (16 MB), so that VGG's 4608-row columns
// stay cache- and memory-friendly on every thread.
constexpr std::size_t kMaxColumnFloats = std::size_t{1} << 22;

int ConvOutputSize(int size, int kernel, int stride, int padding) {
  return size + 2 * padding < kernel ? 0 : (size + 2 * padding - kernel) / stride + 1;
}

// Whether an image of this size survives every layer up to the last tap.
bool FitsNetwork(LpipsNet net, int width, int height) {
  for (const LpipsLayerSpec& l : LpipsArchitecture(net)) {
    if (l.kind == Kind::kRelu) continue;
    width = ConvOutputSize(width, l.kernel, l.stride, l.padding);
    height = ConvOutputSize(height, l.kernel, l.stride, l.padding);
    if (width <= 0 || height <= 0) return false;
  }
  return true;
}

int MinimumSize(LpipsNet net) {
  int s = 1;
  while (!FitsNetwork(net, s, s)) ++s;
  return s;
}

// Rows [k·(in·k·k), ...) of the im2col matrix for output rows [y0, y1). [K, P]
void FillColumns(const FeatureMap& input, const ConvWeights& conv, int out_width, int y0, int y1,
                 float* columns) {
  const int k = conv.kernel;
  const int pixels = (y1 - y0) * out_width;
  std::size_t row = 0;
  for (int c = 0; c < conv.in_channels; ++c) {
    for (int ky = 0; ky < k; ++ky) {
      for (int kx = 0; kx < k; ++kx, ++row) {
        float* out = columns + row * pixels;
        for (int oy = y0; oy < y1; ++oy) {
          const int iy = oy * conv.stride - conv.padding + ky;
          const bool row_inside = iy >= 0 && iy < input.height;
          for (int ox = 0; ox < out_width; ++ox) {
            const int ix = ox * conv.stride - conv.padding + kx;
            *out++ = row_inside && ix >= 0 && ix < input.width ? input.at(c, iy, ix) : 0.0f;
          }
        }
      }
    }
  }
}

void ReluInPlace(FeatureMap* map) {
  for (float& v : map->data) v = std::max(v, 0.0f);
}

// x / (|x| + ε) over the channels at each pixel.
FeatureMap NormalizeChannels(const FeatureMap& map) {
  FeatureMap out = map;
  const std::size_t plane = static_cast<std::size_t>(map.height) * map.width;
  for (std::size_t p = 0; p < plane; ++p) {
    double sum_sq = 0.0;
    for (int c = 0; c < map.channels; ++c) {
      const double v = map.data[c * plane + p];
      sum_sq += v * v;
    }
    const float inverse = 1.0f / (static_cast<float>(std::sqrt(sum_sq)) + kNormEpsilon);
    for (int c = 0; c < map.channels; ++c) out.data[c * plane + p] *= inverse;
  }
  return out;
}

}  // namespace

void LpipsOptions::Validate() const {
  Require(input == "3dgs" || input == "lpips", "lpips.input", "must be 3dgs or lpips");
  Require(num_threads >= 0 && num_threads <= kMaxThreads, "lpips.num_threads",
          "must be in [0, " + std::to_string(kMaxThreads) + "]");
}

FeatureMap Conv2d(const FeatureMap& input, const ConvWeights& conv, ThreadPool* pool) {
  MGSO_CHECK(input.channels == conv.in_channels,
             "convolution expects " << conv.in_channels << " channels, got " << input.channels);
  FeatureMap out;
  out.channels = conv.out_channels;
  out.height = ConvOutputSize(input.height, conv.kernel, conv.stride, conv.padding);
  out.width = ConvOutputSize(input.width, conv.kernel, conv.stride, conv.padding);
  MGSO_CHECK(out.height > 0 && out.width > 0, "convolution of a too small input");
  out.data.assign(static_cast<std::size_t>(out.channels) * out.height * out.width, 0.0f);
  const int depth = conv.in_channels * conv.kernel * conv.kernel;  // K
  // Bands small enough for the column buffer, and at least 3 per thread so that every
  // layer (the deep ones have few rows) keeps the pool busy.
  const int threads = pool == nullptr ? 1 : pool->num_threads();
  const std::size_t memory_rows =
      kMaxColumnFloats / (static_cast<std::size_t>(depth) * static_cast<std::size_t>(out.width));
  const std::size_t balance_rows =
      static_cast<std::size_t>((out.height + 3 * threads - 1) / (3 * threads));
  const int band_rows = static_cast<int>(
      std::clamp<std::size_t>(std::min(memory_rows, threads > 1 ? balance_rows : memory_rows), 1,
                              static_cast<std::size_t>(out.height)));
  const int bands = (out.height + band_rows - 1) / band_rows;
  const Eigen::Map<const RowMatrix> weight(conv.weight.data(), conv.out_channels, depth);
  const Eigen::Map<const Eigen::VectorXf> bias(conv.bias.data(), conv.out_channels);
  const int plane = out.height * out.width;
  auto run_band = [&](int band) {
    const int y0 = band * band_rows;
    const int y1 = std::min(out.height, y0 + band_rows);
    const int pixels = (y1 - y0) * out.width;
    std::vector<float> columns(static_cast<std::size_t>(depth) * pixels);  // [K, P]
    FillColumns(input, conv, out.width, y0, y1, columns.data());
    Eigen::Map<RowMatrix, 0, Eigen::OuterStride<>> result(
        out.data.data() + static_cast<std::size_t>(y0) * out.width, conv.out_channels, pixels,
        Eigen::OuterStride<>(plane));
    result.noalias() = weight * Eigen::Map<const RowMatrix>(columns.data(), depth, pixels);
    result.colwise() += bias;
  };
  if (pool == nullptr || bands == 1) {
    for (int b = 0; b < bands; ++b) run_band(b);
  } else {
    pool->ParallelFor(0, bands, 1, [&](int begin, int end) {
      for (int b = begin; b < end; ++b) run_band(b);
    });
  }
  return out;
}

FeatureMap MaxPool2d(const FeatureMap& input, int kernel, int stride) {
  FeatureMap out;
  out.channels = input.channels;
  out.height = ConvOutputSize(input.height, kernel, stride, 0);
  out.width = ConvOutputSize(input.width, kernel, stride, 0);
  MGSO_CHECK(out.height > 0 && out.width > 0, "max pooling of a too small input");
  out.data.resize(static_cast<std::size_t>(out.channels) * out.height * out.width);
  for (int c = 0; c < out.channels; ++c) {
    for (int y = 0; y < out.height; ++y) {
      for (int x = 0; x < out.width; ++x) {
        float m = -std::numeric_limits<float>::infinity();
        for (int dy = 0; dy < kernel; ++dy) {
          for (int dx = 0; dx < kernel; ++dx) {
            m = std::max(m, input.at(c, y * stride + dy, x * stride + dx));
          }
        }
        out.at(c, y, x) = m;
      }
    }
  }
  return out;
}

Lpips::Lpips(LpipsWeights weights, const LpipsOptions& options)
    : weights_(std::move(weights)), options_(options) {
  options_.Validate();
  std::size_t convs = 0;
  for (const LpipsLayerSpec& l : LpipsArchitecture(weights_.net)) convs += l.kind == Kind::kConv;
  MGSO_CHECK(weights_.convs.size() == convs && weights_.linear.size() == 5,
             "LPIPS weights do not match the " << LpipsNetName(weights_.net) << " network");
  pool_ = std::make_unique<ThreadPool>(options_.num_threads);
}

Lpips::~Lpips() = default;
Lpips::Lpips(Lpips&&) noexcept = default;
Lpips& Lpips::operator=(Lpips&&) noexcept = default;

Lpips Lpips::Load(const std::filesystem::path& weights_file, const LpipsOptions& options) {
  return Lpips(ReadLpipsWeights(weights_file), options);
}

std::string Lpips::Description() const {
  return "LPIPS v0.1 " + LpipsNetName(weights_.net) +
         (options_.input == "3dgs" ? ", inputs in [0, 1] as 3DGS metrics.py"
                                   : ", inputs mapped to [-1, 1] as the lpips package");
}

std::vector<FeatureMap> Lpips::Features(const ImageRgbF& image, const std::string& source) const {
  if (!FitsNetwork(weights_.net, image.width(), image.height())) {
    const int m = MinimumSize(weights_.net);
    throw InputError(source, "the image is " + std::to_string(image.width()) + "x" +
                                 std::to_string(image.height()) + ", too small for LPIPS " +
                                 LpipsNetName(weights_.net) + " (at least " + std::to_string(m) +
                                 "x" + std::to_string(m) + ")");
  }
  FeatureMap x;
  x.channels = 3;
  x.height = image.height();
  x.width = image.width();
  x.data.resize(3 * image.num_pixels());
  const bool rescale = options_.input == "lpips";
  for (int c = 0; c < 3; ++c) {
    for (int y = 0; y < x.height; ++y) {
      for (int xx = 0; xx < x.width; ++xx) {
        const float v = rescale ? 2.0f * image(xx, y, c) - 1.0f : image(xx, y, c);
        x.at(c, y, xx) = (v - kShift[c]) / kScale[c];
      }
    }
  }
  std::vector<FeatureMap> taps;
  std::size_t conv = 0;
  for (const LpipsLayerSpec& l : LpipsArchitecture(weights_.net)) {
    if (l.kind == Kind::kConv) {
      x = Conv2d(x, weights_.convs[conv++], pool_.get());
    } else if (l.kind == Kind::kRelu) {
      ReluInPlace(&x);
    } else {
      x = MaxPool2d(x, l.kernel, l.stride);
    }
    if (l.tap) taps.push_back(NormalizeChannels(x));
  }
  return taps;
}

double Lpips::Distance(const ImageRgbF& a, const ImageRgbF& b, const std::string& a_source,
                       const std::string& b_source) const {
  if (!a.SameSize(b)) {
    throw InputError(a_source + " vs " + b_source,
                     "the images differ in size (" + std::to_string(a.width()) + "x" +
                         std::to_string(a.height()) + " and " + std::to_string(b.width()) + "x" +
                         std::to_string(b.height()) + ")");
  }
  const std::vector<FeatureMap> fa = Features(a, a_source);
  const std::vector<FeatureMap> fb = Features(b, b_source);
  double distance = 0.0;
  for (std::size_t l = 0; l < fa.size(); ++l) {
    const std::size_t plane = static_cast<std::size_t>(fa[l].height) * fa[l].width;
    const std::vector<float>& w = weights_.linear[l];
    double sum = 0.0;
    for (int c = 0; c < fa[l].channels; ++c) {
      double channel = 0.0;
      for (std::size_t p = 0; p < plane; ++p) {
        const double d = fa[l].data[c * plane + p] - fb[l].data[c * plane + p];
        channel += d * d;
      }
      sum += static_cast<double>(w[static_cast<std::size_t>(c)]) * channel;
    }
    distance += sum / static_cast<double>(plane);  // spatial_average
  }
  return distance;
}

double Lpips::Distance(const ImageRgb8& a, const ImageRgb8& b, const std::string& a_source,
                       const std::string& b_source) const {
  return Distance(ToFloatRgb(a), ToFloatRgb(b), a_source, b_source);
}

}  // namespace mgso::eval
