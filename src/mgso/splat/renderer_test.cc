// The whole differentiable pipeline (projection → tile rasterizer → images, and back) on a
// small image: the fast float pipeline's parameter gradients against central finite
// differences of a double-precision evaluation of the same maths (ProjectGaussian<double>
// and a plain per-pixel compositor written here), and the training loss wired end to end.

#include "mgso/splat/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/splat/image_loss.h"
#include "mgso/util/random.h"

namespace mgso::splat {
namespace {

View SmallView() {
  View view;
  view.camera = PinholeCamera{40, 30, 36.0, 34.0, 19.3, 14.6};
  view.cam_from_world = SE3d(SO3d::Exp(Vec3d(0.02, -0.03, 0.01)), Vec3d(0.05, -0.02, 0.1));
  return view;
}

// A handful of overlapping, anisotropic, rotated Gaussians well inside the view.
Gaussians SmallScene(int n, std::uint64_t seed) {
  SplitMix64 rng(seed);
  Gaussians g = Gaussians::Zeros(n, 0);
  for (int i = 0; i < n; ++i) {
    const double z = 2.0 + rng.Uniform();
    g.position[3 * i + 0] = static_cast<float>((rng.Uniform() - 0.5) * 0.6 * z);
    g.position[3 * i + 1] = static_cast<float>((rng.Uniform() - 0.5) * 0.5 * z);
    g.position[3 * i + 2] = static_cast<float>(z);
    for (int d = 0; d < 3; ++d) {
      g.log_scale[3 * i + d] = static_cast<float>(std::log(0.08 + 0.12 * rng.Uniform()));
      g.color[3 * i + d] = static_cast<float>((rng.Uniform() - 0.5) * 2.0);
    }
    for (int d = 0; d < 4; ++d) g.rotation[4 * i + d] = static_cast<float>(rng.Uniform() - 0.3);
    g.opacity_logit[i] = static_cast<float>(rng.Uniform() * 2.0 - 1.0);
  }
  return g;
}

// L = Σ_p w_c·colour + w_d·depth + w_a·alpha, in double, by the rules of rasterizer.h with
// std::exp: every pixel composites the unculled Gaussians sorted by (depth, index).
struct Weights {
  std::vector<double> color, depth, alpha;
};

// The map's parameters in double, so that finite differences can step below float's
// resolution.
struct DoubleParams {
  std::array<std::vector<double>, kNumParams> data;
  explicit DoubleParams(const Gaussians& g) {
    for (int p = 0; p < kNumParams; ++p) {
      const std::vector<float>& from = g.Data(static_cast<Param>(p));
      data[p].assign(from.begin(), from.end());
    }
  }
  std::vector<double>& operator[](Param p) { return data[static_cast<int>(p)]; }
  const std::vector<double>& operator[](Param p) const { return data[static_cast<int>(p)]; }
};

struct ReferenceResult {
  double loss = 0.0;
  std::uint64_t decisions = 0;  // hash of every skip/clamp decision: FD steps must not flip one
};

// L = Σ_p w_c·colour + w_d·depth + w_a·alpha, in double, by the rules of rasterizer.h with
// std::exp: every pixel composites the unculled Gaussians sorted by (depth, index).
ReferenceResult ReferenceLoss(const DoubleParams& g, int n, const View& view,
                              const RenderOptions& options, const Weights& w) {
  const ProjectionCamera<double> camera = MakeProjectionCamera<double>(view, options.projection);
  std::vector<ProjectedGaussian<double>> projected;
  for (int i = 0; i < n; ++i) {
    GaussianParams<double> p;
    for (int d = 0; d < 3; ++d) {
      p.position[d] = g[Param::kPosition][3 * i + d];
      p.log_scale[d] = g[Param::kLogScale][3 * i + d];
      p.color[d] = g[Param::kColor][3 * i + d];
    }
    for (int d = 0; d < 4; ++d) p.rotation[d] = g[Param::kRotation][4 * i + d];
    p.opacity_logit = g[Param::kOpacity][i];
    p.sh_rest = nullptr;
    ProjectedGaussian<double> out;
    if (!ProjectGaussian(camera, options.projection, 0, p, &out)) continue;
    projected.push_back(out);
  }
  std::vector<int> order(projected.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return projected[a].depth < projected[b].depth; });
  const RasterOptions& r = options.raster;
  ReferenceResult result;
  auto record = [&](std::uint64_t decision) {
    result.decisions = Mix64(result.decisions ^ decision);
  };
  for (int k : order) record(static_cast<std::uint64_t>(k));
  const int width = view.camera.width;
  for (int y = 0; y < view.camera.height; ++y) {
    for (int x = 0; x < width; ++x) {
      double t = 1.0;
      double color[3] = {0, 0, 0};
      double depth = 0.0;
      for (int k : order) {
        const ProjectedGaussian<double>& q = projected[k];
        const double dx = q.mean2d.x() - x;
        const double dy = q.mean2d.y() - y;
        const double power =
            -0.5 * (q.conic[0] * dx * dx + q.conic[2] * dy * dy) - q.conic[1] * dx * dy;
        if (power > 0.0) continue;
        const double raw = q.opacity * std::exp(power);
        record(raw > double{r.max_alpha} ? 1 : 0);
        const double alpha = std::min(double{r.max_alpha}, raw);
        if (alpha < double{r.min_alpha}) continue;
        record(2);
        const double next = t * (1.0 - alpha);
        if (next < double{r.min_transmittance}) break;
        for (int c = 0; c < 3; ++c) color[c] += alpha * t * q.rgb[c];
        depth += alpha * t * q.depth;
        t = next;
      }
      const std::size_t p = static_cast<std::size_t>(y) * width + x;
      for (int c = 0; c < 3; ++c) {
        result.loss += w.color[3 * p + c] * (color[c] + t * double{r.background[c]});
      }
      result.loss += w.depth[p] * depth + w.alpha[p] * (1.0 - t);
    }
  }
  return result;
}

std::vector<float> ToFloat(const std::vector<double>& values) {
  std::vector<float> out(values.size());
  for (std::size_t k = 0; k < values.size(); ++k) out[k] = static_cast<float>(values[k]);
  return out;
}

TEST(RenderPipeline, ParameterGradientsMatchFiniteDifferencesInDouble) {
  const View view = SmallView();
  const Gaussians scene = SmallScene(7, 11);
  RenderOptions options;
  options.raster.background[0] = 0.2f;
  options.raster.background[2] = 0.6f;
  const int pixels = view.camera.width * view.camera.height;
  SplitMix64 rng(5);
  Weights w;
  for (int k = 0; k < 3 * pixels; ++k) w.color.push_back(rng.Uniform() - 0.5);
  for (int k = 0; k < pixels; ++k) w.depth.push_back(0.1 * (rng.Uniform() - 0.5));
  for (int k = 0; k < pixels; ++k) w.alpha.push_back(rng.Uniform() - 0.5);

  Renderer renderer(options);
  renderer.Render(scene, view);
  PixelGradients pixel_grads;
  pixel_grads.color = ToFloat(w.color);
  pixel_grads.depth = ToFloat(w.depth);
  pixel_grads.alpha = ToFloat(w.alpha);
  Gaussians grads = Gaussians::ZerosLike(scene);
  renderer.Backward(scene, view, pixel_grads, &grads);

  const double h = 1e-6;
  const DoubleParams base(scene);
  int checked = 0;
  int flipped = 0;
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    const std::vector<float>& analytic = grads.Data(param);
    double largest = 0.0;
    std::vector<double> numeric(analytic.size());
    std::vector<bool> usable(analytic.size(), true);
    for (std::size_t k = 0; k < analytic.size(); ++k) {
      DoubleParams plus = base;
      DoubleParams minus = base;
      plus[param][k] += h;
      minus[param][k] -= h;
      const ReferenceResult a = ReferenceLoss(plus, scene.size(), view, options, w);
      const ReferenceResult b = ReferenceLoss(minus, scene.size(), view, options, w);
      usable[k] = a.decisions == b.decisions;  // no pixel crossed a skip/clamp threshold
      numeric[k] = (a.loss - b.loss) / (2.0 * h);
      if (usable[k]) largest = std::max(largest, std::abs(numeric[k]));
    }
    for (std::size_t k = 0; k < analytic.size(); ++k) {
      if (!usable[k]) {
        ++flipped;
        continue;
      }
      EXPECT_NEAR(double{analytic[k]}, numeric[k], 2e-3 * largest + 1e-3 * std::abs(numeric[k]))
          << "parameter " << p << " value " << k;
      ++checked;
    }
    if (!analytic.empty()) {
      EXPECT_GT(largest, 0.0) << "parameter " << p << " has no gradient";
    }
  }
  EXPECT_LE(flipped, 3);
  checked += flipped;
  EXPECT_EQ(checked, 7 * (3 + 3 + 4 + 1 + 3));
}

// The image loss through the whole pipeline: the analytic gradient against central
// differences of the float pipeline itself, so a mis-wired stage (a gradient dropped, a sign,
// a transposed index) cannot pass. D-SSIM alone (λ = 1): L1's kinks at r = t would make
// finite differences of this size meaningless; its gradient is tested in image_loss_test.
TEST(RenderPipeline, TrainingLossGradientMatchesFiniteDifferences) {
  const View view = SmallView();
  const Gaussians scene = SmallScene(7, 3);
  const Gaussians other = SmallScene(7, 4);
  Renderer renderer;
  const std::vector<float> target = renderer.Render(other, view).color;
  ImageLossOptions loss_options;
  loss_options.ssim_weight = 1.0f;
  ImageLoss loss(loss_options);
  const int w = view.camera.width;
  const int hgt = view.camera.height;
  auto evaluate = [&](const Gaussians& g) {
    const RenderOutput& out = renderer.Render(g, view);
    return loss.Evaluate(out.color.data(), target.data(), w, hgt, 3, nullptr);
  };
  const RenderOutput& out = renderer.Render(scene, view);
  PixelGradients pixel_grads;
  pixel_grads.color.assign(out.color.size(), 0.0f);
  loss.Evaluate(out.color.data(), target.data(), w, hgt, 3, pixel_grads.color.data());
  Gaussians grads = Gaussians::ZerosLike(scene);
  renderer.Backward(scene, view, pixel_grads, &grads);

  // Central differences at h and h/2: where they disagree a skip threshold was crossed in
  // between (the float loss is piecewise smooth), and that entry is not compared.
  auto central = [&](Param param, std::size_t k, float h) {
    Gaussians plus = scene;
    Gaussians minus = scene;
    plus.Data(param)[k] += h;
    minus.Data(param)[k] -= h;
    const double step = double{plus.Data(param)[k]} - double{minus.Data(param)[k]};
    return (evaluate(plus) - evaluate(minus)) / step;
  };
  int compared = 0;
  int total = 0;
  for (int p = 0; p < kNumParams - 1; ++p) {
    const auto param = static_cast<Param>(p);
    std::vector<double> coarse;
    std::vector<double> fine;
    double largest = 0.0;
    for (std::size_t k = 0; k < grads.Data(param).size(); ++k) {
      coarse.push_back(central(param, k, 2e-3f));
      fine.push_back(central(param, k, 1e-3f));
      largest = std::max(largest, std::abs(fine.back()));
    }
    for (std::size_t k = 0; k < fine.size(); ++k) {
      ++total;
      const double tolerance = 0.02 * largest + 0.02 * std::abs(fine[k]);
      if (std::abs(coarse[k] - fine[k]) > 0.5 * tolerance) continue;
      ++compared;
      EXPECT_NEAR(double{grads.Data(param)[k]}, fine[k], tolerance)
          << "parameter " << p << " value " << k;
    }
  }
  EXPECT_GE(compared, total * 8 / 10) << "too few smooth entries to compare";
}

TEST(RenderPipeline, BackwardAddsIntoTheGradients) {
  const View view = SmallView();
  const Gaussians scene = SmallScene(5, 8);
  Renderer renderer;
  const RenderOutput& out = renderer.Render(scene, view);
  PixelGradients pixel_grads;
  pixel_grads.color.assign(out.color.size(), 0.25f);
  Gaussians once = Gaussians::ZerosLike(scene);
  renderer.Backward(scene, view, pixel_grads, &once);
  Gaussians twice = Gaussians::ZerosLike(scene);
  renderer.Backward(scene, view, pixel_grads, &twice);
  renderer.Backward(scene, view, pixel_grads, &twice);
  for (std::size_t k = 0; k < once.position.size(); ++k) {
    EXPECT_FLOAT_EQ(twice.position[k], 2.0f * once.position[k]);
  }
}

}  // namespace
}  // namespace mgso::splat
