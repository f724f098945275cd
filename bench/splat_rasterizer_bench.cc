// The tile rasterizer, forward and backward, at 160×120, 320×240 and 640×480 with 5k, 50k
// and 200k Gaussians (the speed bar: OpenSplat's CPU backend takes 54 / 165 / 490 ms for a
// whole training iteration with 5k Gaussians at these sizes).
//
// Scene: points uniform in the view frustum at depths 1.5–8, world scales chosen so that
// at 320×240 the 3σ radii run from 1 to 20 px (log-uniform; they scale with the
// resolution, as a fixed scene's do), anisotropy up to 3:1, opacities 0.1–0.9, radii from
// gsplat's opacity-aware extent. Counters: instances (tile, Gaussian pairs), their mean
// and maximum per tile.

#include <algorithm>
#include <cmath>
#include <numbers>

#include <benchmark/benchmark.h>

#include "mgso/splat/rasterizer.h"
#include "mgso/util/random.h"

namespace mgso::splat {
namespace {

double Uniform(SplitMix64& rng, double lo, double hi) { return lo + (hi - lo) * rng.Uniform(); }

ProjectedGaussians FrustumScene(int width, int height, int n) {
  SplitMix64 rng(2024);
  ProjectedGaussians g;
  g.width = width;
  g.height = height;
  g.Resize(n);
  const double f = 0.8 * width, cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
  const double f_320 = 0.8 * 320;
  for (int i = 0; i < n; ++i) {
    const double z = Uniform(rng, 1.5, 8.0);
    const double x = Uniform(rng, -1.1, 1.1) * z * cx / f;
    const double y = Uniform(rng, -1.1, 1.1) * z * cy / f;
    // World scale: σ at 320×240 log-uniform in [1/3, 20/3] px.
    const double sigma_320 = std::exp(Uniform(rng, std::log(1.0 / 3.0), std::log(20.0 / 3.0)));
    const double scale = sigma_320 * z / f_320;
    const double s1 = f * scale / z, s2 = s1 * Uniform(rng, 0.33, 1.0);
    const double theta = Uniform(rng, 0, std::numbers::pi);
    const double c = std::cos(theta), s = std::sin(theta);
    const double a = c * c * s1 * s1 + s * s * s2 * s2 + 0.3;
    const double b = c * s * (s1 * s1 - s2 * s2);
    const double d = s * s * s1 * s1 + c * c * s2 * s2 + 0.3;
    const double det = a * d - b * b;
    const double o = Uniform(rng, 0.1, 0.9);
    g.mean2d[2 * i] = static_cast<float>(f * x / z + cx);
    g.mean2d[2 * i + 1] = static_cast<float>(f * y / z + cy);
    g.conic[3 * i] = static_cast<float>(d / det);
    g.conic[3 * i + 1] = static_cast<float>(-b / det);
    g.conic[3 * i + 2] = static_cast<float>(a / det);
    g.opacity[i] = static_cast<float>(o);
    for (int ch = 0; ch < 3; ++ch) g.rgb[3 * i + ch] = static_cast<float>(Uniform(rng, 0, 1));
    g.depth[i] = static_cast<float>(z);
    const double k = std::min(3.33, std::sqrt(2.0 * std::log(255.0 * o)));
    g.radius[2 * i] = static_cast<std::int32_t>(std::ceil(k * std::sqrt(a)));
    g.radius[2 * i + 1] = static_cast<std::int32_t>(std::ceil(k * std::sqrt(d)));
  }
  return g;
}

PixelGradients RandomPixelGradients(int width, int height) {
  SplitMix64 rng(7);
  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  PixelGradients pg;
  pg.color.resize(3 * pixels);
  pg.depth.resize(pixels);
  for (float& v : pg.color) v = static_cast<float>(Uniform(rng, -1e-3, 1e-3));
  for (float& v : pg.depth) v = static_cast<float>(Uniform(rng, -1e-4, 1e-4));
  return pg;
}

void SetCounters(benchmark::State& state, const Rasterizer& r) {
  const TileBinning& b = r.binning();
  int max_per_tile = 0;
  for (int t = 0; t < b.num_tiles(); ++t) {
    max_per_tile = std::max(max_per_tile, static_cast<int>(b.Tile(t).size()));
  }
  state.counters["instances"] = b.num_instances();
  state.counters["per_tile"] = static_cast<double>(b.num_instances()) / b.num_tiles();
  state.counters["max_tile"] = max_per_tile;
  state.counters["threads"] = r.num_threads();
}

RasterOptions OptionsWithThreads(int threads) {
  RasterOptions o;
  o.num_threads = threads;
  return o;
}

// Arguments: image width (height = 3/4 of it), number of Gaussians, threads. With one
// thread the CPU time is the work, a figure that a loaded machine disturbs less.
void BM_RasterForward(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0)), height = width * 3 / 4;
  const ProjectedGaussians g = FrustumScene(width, height, static_cast<int>(state.range(1)));
  Rasterizer rasterizer(OptionsWithThreads(static_cast<int>(state.range(2))));
  RenderOutput out;
  for (auto _ : state) {
    rasterizer.Forward(g, &out);
    benchmark::DoNotOptimize(out.color.data());
  }
  SetCounters(state, rasterizer);
}

void BM_RasterBackward(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0)), height = width * 3 / 4;
  const ProjectedGaussians g = FrustumScene(width, height, static_cast<int>(state.range(1)));
  const PixelGradients pg = RandomPixelGradients(width, height);
  Rasterizer rasterizer(OptionsWithThreads(static_cast<int>(state.range(2))));
  RenderOutput out;
  ProjectedGradients grads;
  rasterizer.Forward(g, &out);
  for (auto _ : state) {
    rasterizer.Backward(g, out, pg, &grads);
    benchmark::DoNotOptimize(grads.mean2d.data());
  }
  SetCounters(state, rasterizer);
}

void RasterArgs(benchmark::internal::Benchmark* b) {
  for (const int threads : {2, 1}) {
    for (const int n : {5000, 50000, 200000}) {
      if (threads == 1 && n > 5000) continue;
      for (const int width : {160, 320, 640}) b->Args({width, n, threads});
    }
  }
  b->ArgNames({"width", "gaussians", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime();
}
BENCHMARK(BM_RasterForward)->Apply(RasterArgs);
BENCHMARK(BM_RasterBackward)->Apply(RasterArgs);

}  // namespace
}  // namespace mgso::splat

BENCHMARK_MAIN();
