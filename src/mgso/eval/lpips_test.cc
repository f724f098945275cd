#include "mgso/eval/lpips.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "mgso/image/convert.h"
#include "mgso/testing/expect_error.h"
#include "mgso/testing/temp_dir.h"
#include "mgso/util/error.h"
#include "mgso/util/thread_pool.h"

namespace mgso::eval {
namespace {

using testing::ExpectInputError;

// ---------------------------------------------------------------------------------------------
// An independent naive LPIPS in double: direct convolution loops, the layer sequence of
// torchvision's AlexNet / VGG16 and the LPIPS head written out here from the papers.

struct Tensor {
  int c = 0, h = 0, w = 0;
  std::vector<double> v;
  Tensor(int c_, int h_, int w_) : c(c_), h(h_), w(w_), v(static_cast<std::size_t>(c_) * h_ * w_) {}
  double& at(int k, int y, int x) { return v[(static_cast<std::size_t>(k) * h + y) * w + x]; }
  double at(int k, int y, int x) const { return v[(static_cast<std::size_t>(k) * h + y) * w + x]; }
};

Tensor NaiveConv(const Tensor& in, const ConvWeights& conv, int stride, int padding) {
  const int k = conv.kernel;
  Tensor out(conv.out_channels, (in.h + 2 * padding - k) / stride + 1,
             (in.w + 2 * padding - k) / stride + 1);
  for (int o = 0; o < out.c; ++o) {
    for (int y = 0; y < out.h; ++y) {
      for (int x = 0; x < out.w; ++x) {
        double sum = conv.bias[o];
        for (int i = 0; i < in.c; ++i) {
          for (int ky = 0; ky < k; ++ky) {
            for (int kx = 0; kx < k; ++kx) {
              const int iy = y * stride - padding + ky;
              const int ix = x * stride - padding + kx;
              if (iy < 0 || ix < 0 || iy >= in.h || ix >= in.w) continue;
              const double w =
                  conv.weight[((static_cast<std::size_t>(o) * in.c + i) * k + ky) * k + kx];
              sum += w * in.at(i, iy, ix);
            }
          }
        }
        out.at(o, y, x) = sum;
      }
    }
  }
  return out;
}

Tensor NaivePool(const Tensor& in, int k, int s) {
  Tensor out(in.c, (in.h - k) / s + 1, (in.w - k) / s + 1);
  for (int c = 0; c < in.c; ++c)
    for (int y = 0; y < out.h; ++y)
      for (int x = 0; x < out.w; ++x) {
        double m = -1e300;
        for (int dy = 0; dy < k; ++dy)
          for (int dx = 0; dx < k; ++dx) m = std::max(m, in.at(c, y * s + dy, x * s + dx));
        out.at(c, y, x) = m;
      }
  return out;
}

void NaiveRelu(Tensor* t) {
  for (double& v : t->v) v = std::max(v, 0.0);
}

Tensor NaiveNormalize(const Tensor& t) {
  Tensor out = t;
  for (int y = 0; y < t.h; ++y)
    for (int x = 0; x < t.w; ++x) {
      double n = 0.0;
      for (int c = 0; c < t.c; ++c) n += t.at(c, y, x) * t.at(c, y, x);
      n = std::sqrt(n) + 1e-10;
      for (int c = 0; c < t.c; ++c) out.at(c, y, x) = t.at(c, y, x) / n;
    }
  return out;
}

std::vector<Tensor> NaiveFeatures(const LpipsWeights& wts, const ImageRgb8& image, bool rescale) {
  const double shift[3] = {-0.030, -0.088, -0.188};
  const double scale[3] = {0.458, 0.448, 0.450};
  Tensor x(3, image.height(), image.width());
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < x.h; ++y)
      for (int xx = 0; xx < x.w; ++xx) {
        double v = image(xx, y, c) / 255.0;
        if (rescale) v = 2.0 * v - 1.0;
        x.at(c, y, xx) = (v - shift[c]) / scale[c];
      }
  std::vector<Tensor> taps;
  auto conv_relu = [&](int i, int stride, int padding) {
    x = NaiveConv(x, wts.convs[i], stride, padding);
    NaiveRelu(&x);
  };
  if (wts.net == LpipsNet::kAlex) {
    conv_relu(0, 4, 2);
    taps.push_back(NaiveNormalize(x));
    x = NaivePool(x, 3, 2);
    conv_relu(1, 1, 2);
    taps.push_back(NaiveNormalize(x));
    x = NaivePool(x, 3, 2);
    for (int i = 2; i < 5; ++i) {
      conv_relu(i, 1, 1);
      taps.push_back(NaiveNormalize(x));
    }
  } else {
    const int per_block[5] = {2, 2, 3, 3, 3};
    int conv = 0;
    for (int b = 0; b < 5; ++b) {
      if (b > 0) x = NaivePool(x, 2, 2);
      for (int k = 0; k < per_block[b]; ++k) conv_relu(conv++, 1, 1);
      taps.push_back(NaiveNormalize(x));
    }
  }
  return taps;
}

double NaiveLpips(const LpipsWeights& w, const ImageRgb8& a, const ImageRgb8& b, bool rescale) {
  const std::vector<Tensor> fa = NaiveFeatures(w, a, rescale);
  const std::vector<Tensor> fb = NaiveFeatures(w, b, rescale);
  double d = 0.0;
  for (std::size_t l = 0; l < fa.size(); ++l) {
    double layer = 0.0;
    for (int y = 0; y < fa[l].h; ++y)
      for (int x = 0; x < fa[l].w; ++x)
        for (int c = 0; c < fa[l].c; ++c) {
          const double diff = fa[l].at(c, y, x) - fb[l].at(c, y, x);
          layer += static_cast<double>(w.linear[l][c]) * diff * diff;
        }
    d += layer / (fa[l].h * fa[l].w);
  }
  return d;
}

// ---------------------------------------------------------------------------------------------

ImageRgb8 TestImage(int w, int h, double phase, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> noise(-20, 20);
  ImageRgb8 image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        const double v = 128 + 90 * std::sin(0.3 * x + phase + c) * std::cos(0.23 * y + 0.5 * c);
        image(x, y, c) =
            static_cast<std::uint8_t>(std::clamp(static_cast<int>(v) + noise(rng), 0, 255));
      }
  return image;
}

FeatureMap RandomMap(int c, int h, int w, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  FeatureMap m{c, h, w, std::vector<float>(static_cast<std::size_t>(c) * h * w)};
  for (float& v : m.data) v = n(rng);
  return m;
}

ConvWeights RandomConv(int in, int out, int k, int stride, int padding, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 0.2f);
  ConvWeights c{in, out, k, stride, padding, {}, {}};
  c.weight.resize(static_cast<std::size_t>(out) * in * k * k);
  for (float& v : c.weight) v = n(rng);
  c.bias.resize(static_cast<std::size_t>(out));
  for (float& v : c.bias) v = n(rng);
  return c;
}

Tensor ToTensor(const FeatureMap& m) {
  Tensor t(m.channels, m.height, m.width);
  for (std::size_t k = 0; k < m.data.size(); ++k) t.v[k] = m.data[k];
  return t;
}

void ExpectMapsNear(const FeatureMap& got, const Tensor& want, double tolerance) {
  ASSERT_EQ(got.channels, want.c);
  ASSERT_EQ(got.height, want.h);
  ASSERT_EQ(got.width, want.w);
  for (std::size_t k = 0; k < want.v.size(); ++k) {
    ASSERT_NEAR(got.data[k], want.v[k], tolerance * (1.0 + std::abs(want.v[k]))) << "at " << k;
  }
}

TEST(Conv2d, MatchesNaiveConvolution) {
  ThreadPool pool(2);
  struct Case {
    int in, out, k, stride, padding, h, w;
  };
  // AlexNet's first layer, a 5×5 with padding 2, and a 64-channel 3×3 large enough to be
  // split into several bands of rows.
  for (const Case& c :
       {Case{3, 8, 11, 4, 2, 41, 37}, Case{7, 5, 5, 1, 2, 13, 11}, Case{64, 8, 3, 1, 1, 80, 200}}) {
    const FeatureMap input = RandomMap(c.in, c.h, c.w, 1);
    const ConvWeights conv = RandomConv(c.in, c.out, c.k, c.stride, c.padding, 2);
    const Tensor want = NaiveConv(ToTensor(input), conv, c.stride, c.padding);
    ExpectMapsNear(Conv2d(input, conv, &pool), want, 1e-4);
    ExpectMapsNear(Conv2d(input, conv, nullptr), want, 1e-4);
  }
}

TEST(MaxPool2d, MatchesNaivePooling) {
  const FeatureMap input = RandomMap(3, 15, 12, 3);
  ExpectMapsNear(MaxPool2d(input, 3, 2), NaivePool(ToTensor(input), 3, 2), 0.0);
  ExpectMapsNear(MaxPool2d(input, 2, 2), NaivePool(ToTensor(input), 2, 2), 0.0);
  EXPECT_EQ(MaxPool2d(input, 3, 2).height, 7);  // floor((15 − 3) / 2) + 1
  EXPECT_EQ(MaxPool2d(input, 2, 2).width, 6);
}

TEST(LpipsArchitecture, TorchvisionLayout) {
  EXPECT_EQ(LpipsTapChannels(LpipsNet::kAlex), (std::vector<int>{64, 192, 384, 256, 256}));
  EXPECT_EQ(LpipsTapChannels(LpipsNet::kVgg), (std::vector<int>{64, 128, 256, 512, 512}));
  std::vector<int> alex_taps;
  for (const LpipsLayerSpec& l : LpipsArchitecture(LpipsNet::kAlex)) {
    if (l.tap) alex_taps.push_back(l.index);
  }
  EXPECT_EQ(alex_taps, (std::vector<int>{1, 4, 7, 9, 11}));
  std::vector<int> vgg_taps;
  int vgg_convs = 0;
  for (const LpipsLayerSpec& l : LpipsArchitecture(LpipsNet::kVgg)) {
    if (l.tap) vgg_taps.push_back(l.index);
    vgg_convs += l.kind == LpipsLayerSpec::Kind::kConv;
  }
  EXPECT_EQ(vgg_taps, (std::vector<int>{3, 8, 15, 22, 29}));
  EXPECT_EQ(vgg_convs, 13);
}

TEST(Lpips, AlexNetMatchesNaiveReference) {
  const LpipsWeights weights = RandomLpipsWeights(LpipsNet::kAlex, 7);
  const ImageRgb8 a = TestImage(64, 60, 0.0, 1);
  const ImageRgb8 b = TestImage(64, 60, 0.4, 2);
  for (const std::string input : {"3dgs", "lpips"}) {
    LpipsOptions options;
    options.input = input;
    options.num_threads = 2;
    const Lpips lpips(weights, options);
    const double want = NaiveLpips(weights, a, b, input == "lpips");
    const double got = lpips.Distance(a, b);
    EXPECT_GT(want, 1e-3);
    EXPECT_NEAR(got, want, 1e-4 * want) << input;
  }
}

TEST(Lpips, VggMatchesNaiveReference) {
  const LpipsWeights weights = RandomLpipsWeights(LpipsNet::kVgg, 8);
  const ImageRgb8 a = TestImage(20, 18, 0.0, 3);
  const ImageRgb8 b = TestImage(20, 18, 0.7, 4);
  const Lpips lpips(weights);
  const double want = NaiveLpips(weights, a, b, false);
  EXPECT_GT(want, 1e-3);
  EXPECT_NEAR(lpips.Distance(a, b), want, 1e-4 * want);
}

TEST(Lpips, DistanceProperties) {
  LpipsWeights weights = RandomLpipsWeights(LpipsNet::kAlex, 9);
  const ImageRgb8 a = TestImage(48, 40, 0.0, 5);
  const ImageRgb8 b = TestImage(48, 40, 0.2, 6);
  const Lpips lpips(weights);
  EXPECT_EQ(lpips.Distance(a, a), 0.0);
  const double d = lpips.Distance(a, b);
  EXPECT_GT(d, 0.0);
  EXPECT_DOUBLE_EQ(lpips.Distance(b, a), d);
  // A farther image is farther.
  EXPECT_GT(lpips.Distance(a, TestImage(48, 40, 1.5, 7)), d);
  // Linear in the lin layers' weights.
  for (std::vector<float>& lin : weights.linear)
    for (float& w : lin) w *= 2.0f;
  EXPECT_NEAR(Lpips(weights).Distance(a, b), 2.0 * d, 1e-6 * d);
  // Each tap is unit length at every pixel.
  for (const FeatureMap& f : lpips.Features(ToFloatRgb(a), "a")) {
    const std::size_t plane = static_cast<std::size_t>(f.height) * f.width;
    double n = 0.0;
    for (int c = 0; c < f.channels; ++c) {
      const double v = f.data[c * plane];
      n += v * v;
    }
    EXPECT_NEAR(n, 1.0, 1e-4);
  }
}

TEST(Lpips, BadImagesAreErrors) {
  const Lpips lpips(RandomLpipsWeights(LpipsNet::kAlex, 1));
  ExpectInputError([&] { lpips.Distance(ImageRgb8(40, 40), ImageRgb8(41, 40), "r.png", "f.png"); },
                   {"r.png vs f.png", "differ in size"});
  ExpectInputError([&] { lpips.Distance(ImageRgb8(30, 40), ImageRgb8(30, 40), "r.png", "f.png"); },
                   {"r.png", "30x40", "too small", "31x31"});
  EXPECT_NO_THROW(lpips.Distance(ImageRgb8(31, 31), ImageRgb8(31, 31)));
}

TEST(LpipsWeightsFile, RoundTrips) {
  testing::ScopedTempDir dir;
  const LpipsWeights weights = RandomLpipsWeights(LpipsNet::kAlex, 3);
  WriteLpipsWeights(dir.path() / "alex.lpips", weights);
  const LpipsWeights read = ReadLpipsWeights(dir.path() / "alex.lpips");
  EXPECT_EQ(read.net, LpipsNet::kAlex);
  ASSERT_EQ(read.convs.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(read.convs[i].weight, weights.convs[i].weight);
    EXPECT_EQ(read.convs[i].bias, weights.convs[i].bias);
    EXPECT_EQ(read.convs[i].stride, weights.convs[i].stride);
  }
  EXPECT_EQ(read.linear, weights.linear);
  const ImageRgb8 a = TestImage(40, 40, 0.0, 1);
  const ImageRgb8 b = TestImage(40, 40, 0.3, 2);
  EXPECT_EQ(Lpips::Load(dir.path() / "alex.lpips").Distance(a, b), Lpips(weights).Distance(a, b));
}

// A hand-made file: header lines, then `floats` zeros (or the given values).
void WriteRaw(const std::filesystem::path& path, const std::string& header, std::size_t floats,
              float value = 0.0f) {
  std::ofstream out(path, std::ios::binary);
  out << header;
  const std::vector<float> data(floats, value);
  out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(4 * floats));
}

// The alex header with tensor `skip` left out or `reshape` given another shape.
std::string AlexHeader(const std::string& skip = "", const std::string& reshape = "",
                       std::size_t* floats = nullptr) {
  std::string header = "mgso_lpips 1\nnet alex\n";
  std::size_t n = 0;
  const LpipsWeights w = RandomLpipsWeights(LpipsNet::kAlex, 1);
  const int conv_index[5] = {0, 3, 6, 8, 10};
  auto add = [&](const std::string& name, std::vector<std::size_t> shape) {
    if (name == skip) return;
    if (name == reshape) shape.back() += 1;
    header += "tensor " + name;
    std::size_t count = 1;
    for (std::size_t d : shape) {
      header += " " + std::to_string(d);
      count *= d;
    }
    header += "\n";
    n += count;
  };
  for (int i = 0; i < 5; ++i) {
    const ConvWeights& c = w.convs[i];
    const std::string p = "features." + std::to_string(conv_index[i]);
    add(p + ".weight", {std::size_t(c.out_channels), std::size_t(c.in_channels),
                        std::size_t(c.kernel), std::size_t(c.kernel)});
    add(p + ".bias", {std::size_t(c.out_channels)});
  }
  for (int k = 0; k < 5; ++k)
    add("lin" + std::to_string(k) + ".model.1.weight", {1, w.linear[k].size(), 1, 1});
  add("classifier.1.weight", {4, 2});  // an extra tensor: skipped
  if (floats != nullptr) *floats = n;
  return header + "end_header\n";
}

TEST(LpipsWeightsFile, MalformedFilesAreErrorsNamingTheFile) {
  testing::ScopedTempDir dir;
  const auto path = dir.path() / "w.lpips";
  std::size_t n = 0;
  const std::string good = AlexHeader("", "", &n);
  WriteRaw(path, good, n);
  EXPECT_NO_THROW(ReadLpipsWeights(path));  // the extra tensor is skipped

  ExpectInputError([&] { ReadLpipsWeights(dir.path() / "missing.lpips"); },
                   {"missing.lpips", "does not exist"});
  WriteRaw(path, "PK\x03\x04 a zip\n", 10);
  ExpectInputError([&] { ReadLpipsWeights(path); }, {"w.lpips", "not an MGSO LPIPS weight file"});
  WriteRaw(path, "mgso_lpips 1\nnet resnet\nend_header\n", 0);
  ExpectInputError([&] { ReadLpipsWeights(path); }, {"w.lpips:2", "unknown net 'resnet'"});
  WriteRaw(path, "mgso_lpips 1\nnet alex\ntensor x 3 -1\nend_header\n", 0);
  ExpectInputError([&] { ReadLpipsWeights(path); }, {"w.lpips:3", "bad dimension"});
  WriteRaw(path, "mgso_lpips 1\nnet alex\ntensor features.0.weight 64 3 11 11\n", 0);
  ExpectInputError([&] { ReadLpipsWeights(path); }, {"w.lpips", "no 'end_header'"});
  WriteRaw(path, good, n - 1);
  ExpectInputError([&] { ReadLpipsWeights(path); }, {"w.lpips", "truncated"});
  const std::string without_lin3 = AlexHeader("lin3.model.1.weight", "", &n);
  WriteRaw(path, without_lin3, n);
  ExpectInputError([&] { ReadLpipsWeights(path); },
                   {"w.lpips", "missing tensor lin3.model.1.weight [1, 256, 1, 1]"});
  const std::string reshaped = AlexHeader("", "features.3.weight", &n);
  WriteRaw(path, reshaped, n);
  ExpectInputError([&] { ReadLpipsWeights(path); },
                   {"w.lpips", "features.3.weight has shape [192, 64, 5, 6]", "[192, 64, 5, 5]"});
  AlexHeader("", "", &n);
  WriteRaw(path, good, n, std::nanf(""));
  ExpectInputError([&] { ReadLpipsWeights(path); }, {"w.lpips", "non-finite"});
}

}  // namespace
}  // namespace mgso::eval
