#include "mgso/splat/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <ostream>
#include <string>

#include <gtest/gtest.h>

#include "mgso/splat/reference_rasterizer.h"
#include "mgso/splat/tile_binning.h"
#include "mgso/util/error.h"
#include "mgso/util/random.h"

namespace mgso::splat {
namespace {

double Uniform(SplitMix64& rng, double lo, double hi) { return lo + (hi - lo) * rng.Uniform(); }

// Sets Gaussian i to a 2D Gaussian with standard deviations s1, s2 rotated by theta (plus
// the 0.3 dilation), and its box: the opacity-aware extent of gsplat (the full cut-off
// ellipse) or, when `truncated`, a 2σ box that cuts it.
void SetShape(ProjectedGaussians* g, int i, double s1, double s2, double theta, bool truncated) {
  const double c = std::cos(theta), s = std::sin(theta);
  const double a = c * c * s1 * s1 + s * s * s2 * s2 + 0.3;
  const double b = c * s * (s1 * s1 - s2 * s2);
  const double d = s * s * s1 * s1 + c * c * s2 * s2 + 0.3;
  const double det = a * d - b * b;
  g->conic[3 * i] = static_cast<float>(d / det);
  g->conic[3 * i + 1] = static_cast<float>(-b / det);
  g->conic[3 * i + 2] = static_cast<float>(a / det);
  const auto o = static_cast<double>(g->opacity[i]);
  const double k = truncated ? 2.0 : std::sqrt(2.0 * std::log(std::max(o * 255.0, 1.0))) + 0.1;
  g->radius[2 * i] = static_cast<std::int32_t>(std::ceil(k * std::sqrt(a)));
  g->radius[2 * i + 1] = static_cast<std::int32_t>(std::ceil(k * std::sqrt(d)));
}

// A few hundred Gaussians crossing tile and image borders, with opacities from below
// min_alpha to 1 (clamped), some truncated boxes, some culled, a few indefinite conics, and
// an opaque stack in the middle where the transmittance runs out.
ProjectedGaussians RandomScene(int width, int height, int n, std::uint64_t seed) {
  SplitMix64 rng(seed);
  ProjectedGaussians g;
  g.width = width;
  g.height = height;
  const int stack = 6;
  g.Resize(n + stack);
  for (int i = 0; i < n + stack; ++i) {
    const bool in_stack = i >= n;
    g.mean2d[2 * i] = static_cast<float>(in_stack ? width * 0.5 + Uniform(rng, -3, 3)
                                                  : Uniform(rng, -8, width + 8));
    g.mean2d[2 * i + 1] = static_cast<float>(in_stack ? height * 0.5 + Uniform(rng, -3, 3)
                                                      : Uniform(rng, -8, height + 8));
    const double kind = Uniform(rng, 0, 1);
    double o = Uniform(rng, 0.05, 0.95);
    if (in_stack || kind < 0.15) o = Uniform(rng, 0.97, 1.0);
    if (kind > 0.9) o = Uniform(rng, 0.001, 0.01);
    g.opacity[i] = static_cast<float>(o);
    for (int ch = 0; ch < 3; ++ch) g.rgb[3 * i + ch] = static_cast<float>(Uniform(rng, 0, 1));
    g.depth[i] = static_cast<float>(in_stack ? Uniform(rng, 0.2, 0.4) : Uniform(rng, 0.5, 10));
    const double s1 = in_stack ? 7.0 : std::exp(Uniform(rng, std::log(0.6), std::log(5.0)));
    const double s2 = in_stack ? 6.0 : s1 * Uniform(rng, 0.3, 1.0);
    SetShape(&g, i, s1, s2, Uniform(rng, 0, std::numbers::pi), Uniform(rng, 0, 1) < 0.2);
    if (Uniform(rng, 0, 1) < 0.05) g.radius[2 * i] = g.radius[2 * i + 1] = 0;  // culled
    if (!in_stack && Uniform(rng, 0, 1) < 0.03) {
      // An indefinite conic (not from a real projection): only the power test and the box
      // limit it.
      g.conic[3 * i] = 0.1f;
      g.conic[3 * i + 1] = static_cast<float>(Uniform(rng, -0.5, 0.5));
      g.conic[3 * i + 2] = 0.1f;
      g.radius[2 * i] = g.radius[2 * i + 1] = 4;
    }
  }
  return g;
}

PixelGradients RandomPixelGradients(int width, int height, std::uint64_t seed) {
  SplitMix64 rng(seed);
  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  PixelGradients pg;
  pg.color.resize(3 * pixels);
  pg.depth.resize(pixels);
  pg.alpha.resize(pixels);
  for (float& v : pg.color) v = static_cast<float>(Uniform(rng, -1, 1));
  for (float& v : pg.depth) v = static_cast<float>(Uniform(rng, -0.2, 0.2));
  for (float& v : pg.alpha) v = static_cast<float>(Uniform(rng, -1, 1));
  return pg;
}

RasterOptions TestOptions(int threads) {
  RasterOptions o;
  o.background[0] = 0.2f;
  o.background[1] = 0.5f;
  o.background[2] = 0.9f;
  o.num_threads = threads;
  return o;
}

// Pixels where a float rasterizer and the double reference might take another branch.
constexpr double kMinMargin = 1e-3;

// Zeroes the pixel gradients where a decision is near a threshold, so that both
// implementations get no gradient from them.
void MaskAmbiguousPixels(const ReferenceRender& ref, PixelGradients* pg) {
  for (std::size_t p = 0; p < ref.margin.size(); ++p) {
    if (ref.margin[p] >= kMinMargin) continue;
    for (int ch = 0; ch < 3; ++ch) pg->color[3 * p + ch] = 0.0f;
    pg->depth[p] = 0.0f;
    pg->alpha[p] = 0.0f;
  }
}

// The Gaussian index of the last contributor of pixel (x, y) in the fast rasterizer.
int FastLastContributor(const Rasterizer& r, const RenderOutput& out, int x, int y) {
  const int n = out.num_contributors[static_cast<std::size_t>(y) * out.width + x];
  if (n == 0) return -1;
  const TileBinning& b = r.binning();
  const int tile = (y / kTileSize) * b.tiles_x() + x / kTileSize;
  return b.ranked_ids()[b.Tile(tile)[n - 1].rank];
}

// |a − b| ≤ rel·|b| + abs_frac·max|b| for every element; returns the number of failures.
int CountMismatches(const std::vector<float>& a, const std::vector<double>& b, double rel,
                    double abs_frac, const char* name) {
  EXPECT_EQ(a.size(), b.size()) << name;
  double scale = 1e-12;
  for (double v : b) scale = std::max(scale, std::abs(v));
  int bad = 0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    if (std::abs(static_cast<double>(a[k]) - b[k]) > rel * std::abs(b[k]) + abs_frac * scale) {
      if (bad++ < 5) {
        ADD_FAILURE() << name << "[" << k << "] fast " << a[k] << " reference " << b[k]
                      << " (scale " << scale << ")";
      }
    }
  }
  return bad;
}

struct Size {
  int width, height, gaussians;
};
void PrintTo(const Size& s, std::ostream* os) {
  *os << s.width << "x" << s.height << " with " << s.gaussians << " Gaussians";
}

class RasterizerVsReference : public ::testing::TestWithParam<Size> {};

TEST_P(RasterizerVsReference, ForwardMatches) {
  const Size size = GetParam();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const ProjectedGaussians g = RandomScene(size.width, size.height, size.gaussians, seed);
    const RasterOptions options = TestOptions(2);
    Rasterizer rasterizer(options);
    RenderOutput out;
    rasterizer.Forward(g, &out);
    const ReferenceRender ref = ReferenceRasterize(g, options);
    ASSERT_EQ(out.width, size.width);
    ASSERT_EQ(out.color.size(), ref.color.size());
    int compared = 0, saturated = 0;
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        const std::size_t p = static_cast<std::size_t>(y) * size.width + x;
        if (ref.margin[p] < kMinMargin) continue;
        ++compared;
        saturated += ref.final_transmittance[p] < 1e-3;
        for (int ch = 0; ch < 3; ++ch) {
          ASSERT_NEAR(out.color[3 * p + ch], ref.color[3 * p + ch], 2e-5)
              << "pixel " << x << "," << y << " seed " << seed;
        }
        ASSERT_NEAR(out.depth[p], ref.depth[p], 2e-5 * 10);
        ASSERT_NEAR(out.alpha[p], ref.alpha[p], 2e-5);
        ASSERT_NEAR(out.final_transmittance[p], ref.final_transmittance[p],
                    2e-5 * ref.final_transmittance[p] + 1e-7);
        ASSERT_EQ(FastLastContributor(rasterizer, out, x, y), ref.last_contributor[p])
            << "pixel " << x << "," << y << " seed " << seed;
      }
    }
    EXPECT_GT(compared, 0.9 * size.width * size.height);
    EXPECT_GT(saturated, 5) << "the scene should exercise the transmittance stop";
  }
}

TEST_P(RasterizerVsReference, BackwardMatches) {
  const Size size = GetParam();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const ProjectedGaussians g = RandomScene(size.width, size.height, size.gaussians, seed);
    const RasterOptions options = TestOptions(2);
    const ReferenceRender ref = ReferenceRasterize(g, options);
    PixelGradients pg = RandomPixelGradients(size.width, size.height, seed + 100);
    MaskAmbiguousPixels(ref, &pg);
    Rasterizer rasterizer(options);
    RenderOutput out;
    rasterizer.Forward(g, &out);
    ProjectedGradients grads;
    rasterizer.Backward(g, out, pg, &grads);
    const ReferenceGradients expected = ReferenceRasterizeBackward(g, options, pg);
    const double rel = 1e-3, abs_frac = 1e-4;
    EXPECT_EQ(CountMismatches(grads.rgb, expected.rgb, rel, abs_frac, "rgb"), 0);
    EXPECT_EQ(CountMismatches(grads.opacity, expected.opacity, rel, abs_frac, "opacity"), 0);
    EXPECT_EQ(CountMismatches(grads.mean2d, expected.mean2d, rel, abs_frac, "mean2d"), 0);
    EXPECT_EQ(CountMismatches(grads.conic, expected.conic, rel, abs_frac, "conic"), 0);
    EXPECT_EQ(CountMismatches(grads.depth, expected.depth, rel, abs_frac, "depth"), 0);
    EXPECT_EQ(CountMismatches(grads.abs_mean2d, expected.abs_mean2d, rel, abs_frac, "abs"), 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Rasterizer, RasterizerVsReference,
                         ::testing::Values(Size{64, 48, 300}, Size{70, 50, 300}, Size{16, 16, 40},
                                           Size{33, 7, 30}),
                         [](const ::testing::TestParamInfo<Size>& param_info) {
                           return std::to_string(param_info.param.width) + "x" +
                                  std::to_string(param_info.param.height);
                         });

// L = Σ w · (colour, depth, alpha) of the reference, in double.
double ReferenceLoss(const ProjectedGaussians& g, const RasterOptions& o, const PixelGradients& w,
                     std::uint64_t* hash) {
  const ReferenceRender r = ReferenceRasterize(g, o);
  *hash = r.decision_hash;
  double loss = 0.0;
  for (std::size_t k = 0; k < r.color.size(); ++k) {
    loss += static_cast<double>(w.color[k]) * r.color[k];
  }
  for (std::size_t p = 0; p < r.depth.size(); ++p) {
    loss +=
        static_cast<double>(w.depth[p]) * r.depth[p] + static_cast<double>(w.alpha[p]) * r.alpha[p];
  }
  return loss;
}

// Central difference of ReferenceLoss along one float parameter, or NaN when a decision
// changes inside the step.
double CentralDifference(ProjectedGaussians g, float* (*param)(ProjectedGaussians&, int), int i,
                         double h, const RasterOptions& o, const PixelGradients& w) {
  float* value = param(g, i);
  const float original = *value;
  std::uint64_t h0, h_plus, h_minus;
  ReferenceLoss(g, o, w, &h0);
  *value = static_cast<float>(static_cast<double>(original) + h);
  const float plus = *value;
  const double l_plus = ReferenceLoss(g, o, w, &h_plus);
  *value = static_cast<float>(static_cast<double>(original) - h);
  const float minus = *value;
  const double l_minus = ReferenceLoss(g, o, w, &h_minus);
  if (h_plus != h0 || h_minus != h0) return std::nan("");
  return (l_plus - l_minus) / (static_cast<double>(plus) - static_cast<double>(minus));
}

TEST(RasterizerReference, BackwardMatchesFiniteDifferences) {
  const int width = 40, height = 30, n = 50;
  const ProjectedGaussians g = RandomScene(width, height, n, 7);
  const RasterOptions options = TestOptions(1);
  const PixelGradients w = RandomPixelGradients(width, height, 8);
  const ReferenceGradients grads = ReferenceRasterizeBackward(g, options, w);
  struct Param {
    const char* name;
    float* (*get)(ProjectedGaussians&, int);
    const std::vector<double>* analytic;
    int dims, dim;
    double step;
  };
  const Param params[] = {
      {"u", [](ProjectedGaussians& p, int i) { return &p.mean2d[2 * i]; }, &grads.mean2d, 2, 0,
       1e-3},
      {"v", [](ProjectedGaussians& p, int i) { return &p.mean2d[2 * i + 1]; }, &grads.mean2d, 2, 1,
       1e-3},
      {"A", [](ProjectedGaussians& p, int i) { return &p.conic[3 * i]; }, &grads.conic, 3, 0, 1e-4},
      {"B", [](ProjectedGaussians& p, int i) { return &p.conic[3 * i + 1]; }, &grads.conic, 3, 1,
       1e-4},
      {"C", [](ProjectedGaussians& p, int i) { return &p.conic[3 * i + 2]; }, &grads.conic, 3, 2,
       1e-4},
      {"opacity", [](ProjectedGaussians& p, int i) { return &p.opacity[i]; }, &grads.opacity, 1, 0,
       1e-4},
      {"r", [](ProjectedGaussians& p, int i) { return &p.rgb[3 * i]; }, &grads.rgb, 3, 0, 1e-3},
      {"g", [](ProjectedGaussians& p, int i) { return &p.rgb[3 * i + 1]; }, &grads.rgb, 3, 1, 1e-3},
      {"b", [](ProjectedGaussians& p, int i) { return &p.rgb[3 * i + 2]; }, &grads.rgb, 3, 2, 1e-3},
      {"depth", [](ProjectedGaussians& p, int i) { return &p.depth[i]; }, &grads.depth, 1, 0, 1e-3},
  };
  int checked = 0, skipped = 0, nonzero = 0;
  for (const Param& param : params) {
    for (int i = 0; i < g.size(); ++i) {
      // Conic steps scale with the conic (1e-4 of √(AC), i.e. the Gaussian's size), so that
      // the truncation error stays small for large Gaussians too.
      const double conic_scale = std::sqrt(
          std::abs(static_cast<double>(g.conic[3 * i]) * static_cast<double>(g.conic[3 * i + 2])));
      const double step = param.step * (param.analytic == &grads.conic ? conic_scale : 1.0);
      const double fd = CentralDifference(g, param.get, i, step, options, w);
      if (std::isnan(fd)) {
        ++skipped;
        continue;
      }
      const double analytic = (*param.analytic)[param.dims * i + param.dim];
      ++checked;
      nonzero += std::abs(analytic) > 1e-6;
      EXPECT_NEAR(fd, analytic, 1e-5 + 1e-4 * std::abs(analytic))
          << param.name << " of Gaussian " << i;
    }
  }
  EXPECT_GT(checked, 9 * (checked + skipped) / 10);
  EXPECT_GT(nonzero, checked / 2);
}

TEST(Rasterizer, FastExp2IsAccurate) {
  double worst = 0.0;
  for (int k = 0; k <= 400000; ++k) {
    const float x = -126.0f * static_cast<float>(k) / 400000.0f;
    const double exact = std::exp2(static_cast<double>(x));
    worst = std::max(worst, std::abs(static_cast<double>(FastExp2(x)) - exact) / exact);
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(FastExp2(0.0f), 1.0f);
  EXPECT_EQ(FastExp2(-3.0f), 0.125f);
  EXPECT_GT(FastExp2(-1000.0f), 0.0f);
  EXPECT_LT(FastExp2(-1000.0f), 1e-37f);
}

TEST(Rasterizer, DeterministicForAnyThreadCount) {
  const ProjectedGaussians g = RandomScene(70, 50, 400, 11);
  const PixelGradients pg = RandomPixelGradients(70, 50, 12);
  RenderOutput out[2];
  ProjectedGradients grads[2];
  const int threads[2] = {1, 2};
  for (int k = 0; k < 2; ++k) {
    Rasterizer r(TestOptions(threads[k]));
    r.Forward(g, &out[k]);
    r.Backward(g, out[k], pg, &grads[k]);
  }
  for (int k = 1; k < 2; ++k) {
    EXPECT_EQ(out[k].color, out[0].color);
    EXPECT_EQ(out[k].depth, out[0].depth);
    EXPECT_EQ(out[k].alpha, out[0].alpha);
    EXPECT_EQ(out[k].final_transmittance, out[0].final_transmittance);
    EXPECT_EQ(out[k].num_contributors, out[0].num_contributors);
    EXPECT_EQ(grads[k].mean2d, grads[0].mean2d);
    EXPECT_EQ(grads[k].conic, grads[0].conic);
    EXPECT_EQ(grads[k].opacity, grads[0].opacity);
    EXPECT_EQ(grads[k].rgb, grads[0].rgb);
    EXPECT_EQ(grads[k].depth, grads[0].depth);
    EXPECT_EQ(grads[k].abs_mean2d, grads[0].abs_mean2d);
  }
}

void ExpectBackground(const RenderOutput& out, const RasterOptions& o) {
  for (std::size_t p = 0; p < out.alpha.size(); ++p) {
    for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(out.color[3 * p + ch], o.background[ch]);
    EXPECT_EQ(out.alpha[p], 0.0f);
    EXPECT_EQ(out.final_transmittance[p], 1.0f);
    EXPECT_EQ(out.num_contributors[p], 0);
    EXPECT_EQ(out.depth[p], 0.0f);
  }
}

TEST(Rasterizer, EmptySceneRendersTheBackground) {
  ProjectedGaussians g;
  g.width = 35;
  g.height = 20;
  const RasterOptions o = TestOptions(2);
  Rasterizer r(o);
  RenderOutput out;
  r.Forward(g, &out);
  ASSERT_EQ(out.color.size(), 35u * 20 * 3);
  ExpectBackground(out, o);
  ProjectedGradients grads;
  r.Backward(g, out, RandomPixelGradients(35, 20, 1), &grads);
  EXPECT_TRUE(grads.mean2d.empty());
}

TEST(Rasterizer, AllCulledRendersTheBackgroundAndZeroGradients) {
  ProjectedGaussians g = RandomScene(40, 30, 50, 3);
  std::fill(g.radius.begin(), g.radius.end(), 0);
  const RasterOptions o = TestOptions(2);
  Rasterizer r(o);
  RenderOutput out;
  r.Forward(g, &out);
  ExpectBackground(out, o);
  EXPECT_EQ(r.binning().num_instances(), 0);
  ProjectedGradients grads;
  grads.Resize(3);
  grads.rgb.assign(9, 5.0f);
  r.Backward(g, out, RandomPixelGradients(40, 30, 1), &grads);
  ASSERT_EQ(grads.rgb.size(), 3u * g.size());
  for (float v : grads.rgb) EXPECT_EQ(v, 0.0f);
  for (float v : grads.mean2d) EXPECT_EQ(v, 0.0f);
}

// One Gaussian centred on pixel (8, 8), alone in a 16×16 image.
ProjectedGaussians SingleGaussian(float opacity) {
  ProjectedGaussians g;
  g.width = g.height = 16;
  g.Resize(1);
  g.mean2d = {8.0f, 8.0f};
  g.opacity = {opacity};
  g.rgb = {0.25f, 0.5f, 0.75f};
  g.depth = {2.0f};
  SetShape(&g, 0, 2.0, 1.5, 0.3, false);
  return g;
}

TEST(Rasterizer, GaussianExactlyAtTheAlphaClamp) {
  // o·G = 0.99 = max_alpha at the centre (G = 1 exactly): α is not clamped there (the
  // derivative is the one of o·G), and forward and backward agree with the reference.
  const RasterOptions o = TestOptions(1);
  const ProjectedGaussians g = SingleGaussian(o.max_alpha);
  Rasterizer r(o);
  RenderOutput out;
  r.Forward(g, &out);
  const std::size_t centre = 8 * 16 + 8;
  EXPECT_EQ(out.alpha[centre], o.max_alpha);
  EXPECT_EQ(out.num_contributors[centre], 1);
  PixelGradients pg;
  pg.color.assign(16 * 16 * 3, 0.0f);
  pg.color[3 * centre] = 1.0f;  // L = red at the centre
  ProjectedGradients grads;
  r.Backward(g, out, pg, &grads);
  // ∂red/∂o = G (r − bg_r) = 0.25 − 0.2 at the centre.
  EXPECT_NEAR(grads.opacity[0], 0.25 - 0.2, 1e-6);
  EXPECT_NEAR(grads.rgb[0], o.max_alpha, 1e-6);
  const ReferenceGradients ref = ReferenceRasterizeBackward(g, o, pg);
  EXPECT_NEAR(grads.opacity[0], ref.opacity[0], 1e-6);
}

TEST(Rasterizer, ClampedAlphaPassesNoGradientToOpacityMeanOrConic) {
  const RasterOptions o = TestOptions(1);
  const ProjectedGaussians g = SingleGaussian(1.0f);
  Rasterizer r(o);
  RenderOutput out;
  r.Forward(g, &out);
  const std::size_t centre = 8 * 16 + 8, beside = 8 * 16 + 9;
  EXPECT_EQ(out.alpha[centre], o.max_alpha);
  PixelGradients pg;
  pg.color.assign(16 * 16 * 3, 0.0f);
  pg.color[3 * centre] = 1.0f;
  ProjectedGradients grads;
  r.Backward(g, out, pg, &grads);
  EXPECT_EQ(grads.opacity[0], 0.0f);
  EXPECT_EQ(grads.mean2d[0], 0.0f);
  EXPECT_EQ(grads.conic[0], 0.0f);
  EXPECT_NEAR(grads.rgb[0], o.max_alpha, 1e-6);
  // The unclamped neighbour still passes its gradient on.
  pg.color[3 * beside] = 1.0f;
  r.Backward(g, out, pg, &grads);
  EXPECT_GT(grads.opacity[0], 0.0f);
  EXPECT_NE(grads.mean2d[0], 0.0f);
}

TEST(Rasterizer, StopsBeforeTheTransmittanceRunsOut) {
  // Three opaque Gaussians on the same pixel: after two, T = 0.01² = 1e-4; the third would
  // take it below min_transmittance, so it is not added.
  ProjectedGaussians g;
  g.width = g.height = 16;
  g.Resize(3);
  for (int i = 0; i < 3; ++i) {
    g.mean2d[2 * i] = 4.0f;
    g.mean2d[2 * i + 1] = 5.0f;
    g.opacity[i] = 1.0f;
    g.rgb[3 * i] = 0.1f * static_cast<float>(i + 1);
    g.depth[i] = static_cast<float>(i + 1);
    SetShape(&g, i, 1.0, 1.0, 0.0, false);
  }
  RasterOptions o = TestOptions(1);
  o.min_transmittance = 0.5e-4f;
  Rasterizer r(o);
  RenderOutput out;
  r.Forward(g, &out);
  const std::size_t p = 5 * 16 + 4;
  EXPECT_EQ(out.num_contributors[p], 2);
  EXPECT_NEAR(out.final_transmittance[p], 1e-4, 1e-9);
  EXPECT_NEAR(out.color[3 * p], 0.99 * 0.1 + 0.01 * 0.99 * 0.2 + 1e-4 * 0.2, 1e-6);
}

// With a saturation transmittance the render answers "does the alpha reach 1 − s?" exactly:
// where the full render's alpha is below 1 − s both agree, elsewhere both are at least 1 − s;
// and the fast rasterizer matches the reference with the same option.
TEST(Rasterizer, SaturationStopsOnceTheAlphaIsReached) {
  const ProjectedGaussians g = RandomScene(64, 48, 400, 21);
  RasterOptions full_options = TestOptions(2);
  RasterOptions options = full_options;
  options.saturation_transmittance = 0.7f;
  Rasterizer full(full_options), saturating(options);
  RenderOutput full_out, out;
  full.Forward(g, &full_out);
  saturating.Forward(g, &out);
  const ReferenceRender ref = ReferenceRasterize(g, options);
  int below = 0, reached = 0, fewer = 0;
  for (std::size_t p = 0; p < out.alpha.size(); ++p) {
    if (ref.margin[p] < kMinMargin) continue;
    ASSERT_NEAR(out.alpha[p], ref.alpha[p], 2e-5) << "pixel " << p;
    ASSERT_EQ(out.num_contributors[p] > 0, ref.last_contributor[p] >= 0);
    if (full_out.alpha[p] < 0.3f - 1e-5f) {
      ++below;
      EXPECT_NEAR(out.alpha[p], full_out.alpha[p], 1e-6) << "pixel " << p;
      EXPECT_EQ(out.num_contributors[p], full_out.num_contributors[p]);
    } else if (full_out.alpha[p] > 0.3f + 1e-5f) {
      ++reached;
      EXPECT_GT(out.alpha[p], 0.3f) << "pixel " << p;
      EXPECT_LE(out.alpha[p], full_out.alpha[p] + 1e-6f);
      fewer += out.num_contributors[p] < full_out.num_contributors[p];
    }
  }
  EXPECT_GT(below, 100);
  EXPECT_GT(reached, 100);
  EXPECT_GT(fewer, reached / 2) << "saturated pixels should stop before the full render does";
  options.saturation_transmittance = 1.0f;
  EXPECT_THROW(Rasterizer{options}, InputError);
}

TEST(Rasterizer, WithoutDepthTheDepthImageIsEmptyAndIgnored) {
  const ProjectedGaussians g = RandomScene(40, 30, 80, 5);
  RasterOptions o = TestOptions(2);
  const PixelGradients pg = RandomPixelGradients(40, 30, 6);
  PixelGradients no_depth = pg;
  no_depth.depth.clear();
  Rasterizer with(o);
  RenderOutput out_with;
  ProjectedGradients grads_with;
  with.Forward(g, &out_with);
  with.Backward(g, out_with, no_depth, &grads_with);
  o.render_depth = false;
  Rasterizer without(o);
  RenderOutput out;
  ProjectedGradients grads;
  without.Forward(g, &out);
  EXPECT_TRUE(out.depth.empty());
  EXPECT_EQ(out.color, out_with.color);
  without.Backward(g, out, pg, &grads);
  EXPECT_EQ(grads.mean2d, grads_with.mean2d);
  for (float v : grads.depth) EXPECT_EQ(v, 0.0f);
  // The depth-free kernels give what the full ones give for a zero depth gradient.
  PixelGradients zero_depth = pg;
  std::fill(zero_depth.depth.begin(), zero_depth.depth.end(), 0.0f);
  ProjectedGradients grads_zero;
  with.Backward(g, out_with, zero_depth, &grads_zero);
  EXPECT_EQ(grads.rgb, grads_zero.rgb);
  EXPECT_EQ(grads.opacity, grads_zero.opacity);
  EXPECT_EQ(grads.mean2d, grads_zero.mean2d);
  EXPECT_EQ(grads.conic, grads_zero.conic);
  EXPECT_EQ(grads.abs_mean2d, grads_zero.abs_mean2d);
}

TEST(Rasterizer, BackwardOverwritesAndBuffersAreReused) {
  const ProjectedGaussians g = RandomScene(64, 48, 200, 9);
  const PixelGradients pg = RandomPixelGradients(64, 48, 10);
  Rasterizer r(TestOptions(2));
  RenderOutput out;
  ProjectedGradients first, second;
  r.Forward(g, &out);
  r.Backward(g, out, pg, &first);
  const float* color = out.color.data();
  const TileInstance* instances = r.binning().Tile(0).data();
  second = first;
  r.Forward(g, &out);
  r.Backward(g, out, pg, &second);
  EXPECT_EQ(second.mean2d, first.mean2d);
  EXPECT_EQ(second.opacity, first.opacity);
  EXPECT_EQ(out.color.data(), color);
  EXPECT_EQ(r.binning().Tile(0).data(), instances);
}

TEST(Rasterizer, RejectsCompositingConstantsOutOfRange) {
  RasterOptions o;
  o.max_alpha = 1.0f;  // the backward pass divides by 1 − α
  EXPECT_THROW(Rasterizer{o}, InputError);
  o = RasterOptions{};
  o.min_alpha = 0.995f;
  EXPECT_THROW(Rasterizer{o}, InputError);
  o = RasterOptions{};
  o.min_alpha = 0.0f;  // would bin o = 0, and the backward pass divides by o
  EXPECT_THROW(Rasterizer{o}, InputError);
  o = RasterOptions{};
  o.min_transmittance = -1.0f;
  EXPECT_THROW(Rasterizer{o}, InputError);
}

// ---- TileBinning ----

TEST(TileBinning, ListsAreFrontToBackWithTiesByIndex) {
  ProjectedGaussians g = RandomScene(70, 50, 300, 21);
  for (int i = 0; i < g.size(); i += 3) g.depth[i] = 1.0f;  // many equal depths
  // Depths over many magnitudes, so that every radix digit of the keys varies.
  for (int i = 1; i < g.size(); i += 7) g.depth[i] = 1e3f * static_cast<float>(i);
  for (int i = 2; i < g.size(); i += 11) g.depth[i] = 1e-3f * static_cast<float>(i) + 1e-7f;
  TileBinning b;
  ThreadPool pool(2);
  b.Build(g, 1.0f / 255.0f, &pool);
  const auto ids = b.ranked_ids();
  for (int r = 1; r < b.num_ranked(); ++r) {
    const int i = ids[r - 1], j = ids[r];
    EXPECT_TRUE(g.depth[i] < g.depth[j] || (g.depth[i] == g.depth[j] && i < j));
  }
  for (int t = 0; t < b.num_tiles(); ++t) {
    const auto list = b.Tile(t);
    for (std::size_t k = 1; k < list.size(); ++k) EXPECT_LT(list[k - 1].rank, list[k].rank);
  }
}

TEST(TileBinning, InstancesOfListsEveryInstanceOnce) {
  const ProjectedGaussians g = RandomScene(64, 48, 300, 22);
  TileBinning b;
  b.Build(g, 1.0f / 255.0f, nullptr);
  std::vector<int> seen(static_cast<std::size_t>(b.num_instances()), 0);
  for (int r = 0; r < b.num_ranked(); ++r) {
    for (const std::int32_t position : b.InstancesOf(r)) {
      ASSERT_GE(position, 0);
      ASSERT_LT(position, b.num_instances());
      ++seen[position];
      // The position is inside some tile's range and holds rank r.
      int tile = 0;
      while (b.TileBegin(tile + 1) <= position) ++tile;
      EXPECT_EQ(b.Tile(tile)[position - b.TileBegin(tile)].rank, r);
    }
  }
  for (int s : seen) EXPECT_EQ(s, 1);
}

// Every pixel that can receive α ≥ min_alpha from a Gaussian (in double, with std::exp) is
// inside the span of that Gaussian's instance in the pixel's tile.
TEST(TileBinning, SpansCoverEveryContributingPixel) {
  for (std::uint64_t seed = 30; seed < 33; ++seed) {
    const ProjectedGaussians g = RandomScene(70, 50, 300, seed);
    const float min_alpha = 1.0f / 255.0f;
    TileBinning b;
    b.Build(g, min_alpha, nullptr);
    std::vector<int> rank_of(static_cast<std::size_t>(g.size()), -1);
    for (int r = 0; r < b.num_ranked(); ++r) rank_of[b.ranked_ids()[r]] = r;
    int contributing = 0;
    for (int i = 0; i < g.size(); ++i) {
      if (g.radius[2 * i] <= 0 || g.radius[2 * i + 1] <= 0) continue;
      const float u = g.mean2d[2 * i], v = g.mean2d[2 * i + 1];
      const auto rx = static_cast<float>(g.radius[2 * i]);
      const auto ry = static_cast<float>(g.radius[2 * i + 1]);
      for (int y = 0; y < g.height; ++y) {
        for (int x = 0; x < g.width; ++x) {
          const auto xf = static_cast<float>(x), yf = static_cast<float>(y);
          if (!(std::ceil(u - rx) <= xf && xf <= std::floor(u + rx) && std::ceil(v - ry) <= yf &&
                yf <= std::floor(v + ry))) {
            continue;
          }
          const double dx = static_cast<double>(u) - x, dy = static_cast<double>(v) - y;
          const auto A = static_cast<double>(g.conic[3 * i]);
          const auto B = static_cast<double>(g.conic[3 * i + 1]);
          const auto C = static_cast<double>(g.conic[3 * i + 2]);
          const double power = -0.5 * (A * dx * dx + C * dy * dy) - B * dx * dy;
          const bool definite =
              IsPositiveDefinite(g.conic[3 * i], g.conic[3 * i + 1], g.conic[3 * i + 2]);
          if (power > 0.0 && !definite) continue;  // skipped by the rule
          const auto o = static_cast<double>(g.opacity[i]);
          if (o * std::exp(std::min(power, 0.0)) < static_cast<double>(min_alpha) * (1 - 1e-6)) {
            continue;
          }
          ++contributing;
          ASSERT_GE(rank_of[i], 0) << "Gaussian " << i << " not binned";
          const int tile = (y / kTileSize) * b.tiles_x() + x / kTileSize;
          const auto list = b.Tile(tile);
          const auto it = std::find_if(list.begin(), list.end(),
                                       [&](const TileInstance& t) { return t.rank == rank_of[i]; });
          ASSERT_NE(it, list.end()) << "Gaussian " << i << " missing from tile " << tile;
          const int lx = x % kTileSize, ly = y % kTileSize;
          EXPECT_TRUE(lx >= it->span.x_begin && lx < it->span.x_end && ly >= it->span.y_begin &&
                      ly < it->span.y_end)
              << "pixel " << x << "," << y << " outside the span of Gaussian " << i;
        }
      }
    }
    EXPECT_GT(contributing, 1000);
  }
}

TEST(TileBinning, CulledAndTransparentGaussiansAreNotBinned) {
  ProjectedGaussians g = RandomScene(32, 32, 20, 40);
  for (int i = 0; i < g.size(); ++i) {
    g.mean2d[2 * i] = 16.0f;
    g.mean2d[2 * i + 1] = 16.0f;
    g.opacity[i] = 0.5f;
    SetShape(&g, i, 2.0, 2.0, 0.0, false);
  }
  g.radius[0] = 0;               // culled
  g.opacity[1] = 0.5f / 255.0f;  // below min_alpha everywhere
  g.mean2d[2 * 2] = -100.0f;     // outside the image
  TileBinning b;
  b.Build(g, 1.0f / 255.0f, nullptr);
  EXPECT_EQ(b.num_ranked(), g.size() - 3);
  for (const int id : b.ranked_ids()) EXPECT_GT(id, 2);
}

TEST(TileBinning, SameResultForAnyThreadCount) {
  // 400 and 20,000 Gaussians, with many equal depths and depths over many magnitudes.
  for (const int n : {400, 20000}) {
    ProjectedGaussians g = RandomScene(70, 50, n, 50);
    for (int i = 0; i < g.size(); i += 5) g.depth[i] = 2.0f;
    for (int i = 1; i < g.size(); i += 13) g.depth[i] = 1e4f * static_cast<float>(i);
    TileBinning serial, parallel;
    serial.Build(g, 1.0f / 255.0f, nullptr);
    ThreadPool pool(2);
    parallel.Build(g, 1.0f / 255.0f, &pool);
    ASSERT_EQ(serial.num_instances(), parallel.num_instances());
    ASSERT_EQ(serial.num_ranked(), parallel.num_ranked());
    const auto ids = parallel.ranked_ids();
    EXPECT_TRUE(std::equal(ids.begin(), ids.end(), serial.ranked_ids().begin()));
    for (int r = 1; r < parallel.num_ranked(); ++r) {
      const int i = ids[r - 1], j = ids[r];
      ASSERT_TRUE(g.depth[i] < g.depth[j] || (g.depth[i] == g.depth[j] && i < j)) << "rank " << r;
    }
    for (int r = 0; r < serial.num_ranked(); ++r) {
      const auto a = serial.InstancesOf(r), b = parallel.InstancesOf(r);
      ASSERT_EQ(a.size(), b.size());
      EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin()));
    }
    for (int t = 0; t < serial.num_tiles(); ++t) {
      const auto a = serial.Tile(t), b = parallel.Tile(t);
      ASSERT_EQ(a.size(), b.size());
      EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size_bytes()), 0);
    }
  }
}

TEST(TileBinning, EllipseRangesBoundTheEllipse) {
  const CutoffEllipse e = MakeCutoffEllipse(0.5f, 0.3f, 0.4f, 0.8f, 1.0f / 255.0f);
  ASSERT_TRUE(e.bounded);
  float x_min, x_max, y_min, y_max;
  ASSERT_TRUE(EllipseXRangeOverBand(e, -100.0f, 100.0f, &x_min, &x_max));
  EXPECT_FLOAT_EQ(x_max, e.half_width);
  EXPECT_FLOAT_EQ(x_min, -e.half_width);
  ASSERT_TRUE(EllipseYRangeOverBand(e, -100.0f, 100.0f, &y_min, &y_max));
  EXPECT_FLOAT_EQ(y_max, e.half_height);
  EXPECT_FALSE(
      EllipseXRangeOverBand(e, e.half_height + 1.0f, e.half_height + 2.0f, &x_min, &x_max));
  // Sampled points of each band lie inside the range.
  for (float y0 = -5.0f; y0 < 5.0f; y0 += 0.7f) {
    if (!EllipseXRangeOverBand(e, y0, y0 + 1.3f, &x_min, &x_max)) continue;
    for (float y = y0; y <= y0 + 1.3f; y += 0.01f) {
      for (float x = -10.0f; x <= 10.0f; x += 0.01f) {
        if (e.a * x * x + 2 * e.b * x * y + e.c * y * y <= e.s) {
          EXPECT_GE(x, x_min - 1e-4f);
          EXPECT_LE(x, x_max + 1e-4f);
        }
      }
    }
  }
}

}  // namespace
}  // namespace mgso::splat
