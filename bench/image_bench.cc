// Image primitives at 640×480: the photometric pyramid, gradients, and the Gaussian pyramid.

#include <random>

#include <benchmark/benchmark.h>

#include "mgso/image/gradient.h"
#include "mgso/image/pyramid.h"

namespace mgso {
namespace {

ImageF NoiseImage(int w, int h) {
  std::mt19937 rng(0);
  std::uniform_real_distribution<float> u(0, 255);
  ImageF image(w, h);
  for (std::size_t i = 0; i < image.num_values(); ++i) image.data()[i] = u(rng);
  return image;
}

void BM_MeanPyramid(benchmark::State& state) {
  const ImageF image = NoiseImage(640, 480);
  for (auto _ : state) benchmark::DoNotOptimize(BuildMeanPyramid(image, 4));
}
BENCHMARK(BM_MeanPyramid)->Unit(benchmark::kMicrosecond);

void BM_GradientsAllLevels(benchmark::State& state) {
  const auto levels = BuildMeanPyramid(NoiseImage(640, 480), 4);
  for (auto _ : state) {
    for (const auto& level : levels) {
      const ImageGradF g = ComputeGradients(level);
      benchmark::DoNotOptimize(SquaredGradientMagnitude(g));
    }
  }
}
BENCHMARK(BM_GradientsAllLevels)->Unit(benchmark::kMicrosecond);

void BM_GaussianPyramidRgb(benchmark::State& state) {
  ImageRgbF image(640, 480);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0, 1);
  for (std::size_t i = 0; i < image.num_values(); ++i) image.data()[i] = u(rng);
  for (auto _ : state) benchmark::DoNotOptimize(BuildGaussianPyramid(image, 3));
}
BENCHMARK(BM_GaussianPyramidRgb)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mgso

BENCHMARK_MAIN();
