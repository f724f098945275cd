// Time of one 3DGS training iteration on the CPU engine (both cores): forward (projection +
// rasterization), backward (L1 + SSIM loss and its gradient, rasterizer backward,
// projection VJP), Adam, at 160×120, 320×240 and 640×480 with 5k, 50k and 200k Gaussians
// (no densification), and the process's peak resident memory after each configuration.
// Prints a Markdown table for docs/splat.md, with the ratio to OpenSplat's CPU backend
// measured on this machine kind (../shared/reference/gaussian_splatting.md §3: 54 / 165 /
// 490 ms per iteration at the three sizes with 5k Gaussians).
//
//   build/bin/mgso_splat_training_bench [--quick | --one WIDTH HEIGHT GAUSSIANS [THREADS
//   [PRIORITY]]]
//
// --one with THREADS and PRIORITY (a class of util/thread_priority.h) times the trainer's
// iteration on a pool of THREADS with workers at PRIORITY, as the real-time mapper's
// (run.mapper_threads at run.mapper_priority); the forward/backward columns keep the
// default pool.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <sys/resource.h>

#include "mgso/splat/image_loss.h"
#include "mgso/splat/renderer.h"
#include "mgso/splat/trainer.h"
#include "mgso/util/random.h"
#include "mgso/util/thread_priority.h"
#include "mgso/util/timer.h"

namespace mgso::splat {
namespace {

// Random Gaussians in the view frustum 2–6 m ahead, world sizes 1–5 cm (a few to ~20 px at
// 640×480), opacities 0.1–0.9, random colours and rotations: a scene like a room's map.
Gaussians RandomScene(int n, std::uint64_t seed) {
  SplitMix64 rng(seed);
  Gaussians g = Gaussians::Zeros(n, 0);
  for (int i = 0; i < n; ++i) {
    const double z = 2.0 + 4.0 * rng.Uniform();
    g.position[3 * i + 0] = static_cast<float>((rng.Uniform() - 0.5) * 1.3 * z);
    g.position[3 * i + 1] = static_cast<float>((rng.Uniform() - 0.5) * 1.0 * z);
    g.position[3 * i + 2] = static_cast<float>(z);
    for (int d = 0; d < 3; ++d) {
      g.log_scale[3 * i + d] = static_cast<float>(std::log(0.01 + 0.04 * rng.Uniform()));
      g.color[3 * i + d] = static_cast<float>((rng.Uniform() - 0.5) / double{kShC0});
    }
    for (int d = 0; d < 4; ++d) g.rotation[4 * i + d] = static_cast<float>(rng.Uniform() - 0.5);
    const double o = 0.1 + 0.8 * rng.Uniform();
    g.opacity_logit[i] = static_cast<float>(std::log(o / (1.0 - o)));
  }
  return g;
}

View MakeView(int width, int height) {
  View view;
  view.camera.width = width;
  view.camera.height = height;
  view.camera.fx = view.camera.fy = 0.82 * width;
  view.camera.cx = 0.5 * width - 0.5;
  view.camera.cy = 0.5 * height - 0.5;
  return view;
}

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Row {
  double forward_ms, backward_ms, iteration_ms, peak_mb;
};

Row Measure(int width, int height, int n, int repetitions, int trainer_threads = 0,
            const char* trainer_priority = "normal") {
  const View view = MakeView(width, height);
  // The target: a render of another scene of the same size.
  Renderer target_renderer;
  const std::vector<float> target = target_renderer.Render(RandomScene(n, 99), view).color;

  const Gaussians scene = RandomScene(n, 7);
  Renderer renderer;
  ImageLoss loss{ImageLossOptions{}};
  std::vector<double> forward, backward;
  Gaussians grads = Gaussians::ZerosLike(scene);
  PixelGradients pixel_grads;
  pixel_grads.color.assign(target.size(), 0.0f);
  for (int r = 0; r < repetitions + 1; ++r) {
    Stopwatch watch;
    const RenderOutput& out = renderer.Render(scene, view);
    const double f = watch.LapMs();
    loss.Evaluate(out.color.data(), target.data(), width, height, 3, pixel_grads.color.data());
    grads.SetZero();
    renderer.Backward(scene, view, pixel_grads, &grads);
    const double b = watch.LapMs();
    if (r > 0) {  // the first run warms the buffers
      forward.push_back(f);
      backward.push_back(b);
    }
  }

  TrainerOptions options;
  // No densification or opacity reset: the same work every step.
  options.densification.start_iteration = 1 << 29;
  options.densification.stop_iteration = (1 << 29) + 1;
  options.densification.opacity_reset_interval = 0;
  Trainer trainer(options, scene, 5.0f);
  trainer.SetNumThreads(trainer_threads, trainer_priority);
  std::vector<double> iteration;
  for (int r = 0; r < repetitions + 1; ++r) {
    Stopwatch watch;
    trainer.Step(view, target.data());
    if (r > 0) iteration.push_back(watch.ElapsedMs());
  }
  return {Median(forward), Median(backward), Median(iteration), PeakRssMb()};
}

int Main(int argc, char** argv) {
  // --one W H N: one configuration, e.g. for a profiler.
  if (argc >= 5 && argc <= 7 && std::strcmp(argv[1], "--one") == 0) {
    const int width = std::atoi(argv[2]), height = std::atoi(argv[3]), n = std::atoi(argv[4]);
    const int threads = argc >= 6 ? std::atoi(argv[5]) : 0;
    const char* priority = argc >= 7 ? argv[6] : "normal";
    if (width <= 0 || height <= 0 || n <= 0 || threads < 0 || !IsThreadPriority(priority)) {
      std::fprintf(stderr, "usage: %s --one WIDTH HEIGHT GAUSSIANS [THREADS [PRIORITY]]\n",
                   argv[0]);
      return 2;
    }
    const Row row = Measure(width, height, n, 30, threads, priority);
    std::printf("%dx%d, %d Gaussians: forward %.2f ms, backward %.2f ms, iteration %.2f ms\n",
                width, height, n, row.forward_ms, row.backward_ms, row.iteration_ms);
    return 0;
  }
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  struct Size {
    int width, height;
    double opensplat_ms;
  };
  const Size sizes[] = {{160, 120, 54.0}, {320, 240, 165.0}, {640, 480, 490.0}};
  const int counts[] = {5000, 50000, 200000};
  std::printf(
      "| size | Gaussians | forward ms | backward ms | iteration ms | it/s | vs OpenSplat CPU | "
      "peak RSS MB |\n|---|---|---|---|---|---|---|---|\n");
  for (const Size& size : sizes) {
    for (int n : counts) {
      if (quick && n > 5000) continue;
      const int repetitions = n >= 200000 ? 5 : (n >= 50000 ? 10 : 30);
      const Row row = Measure(size.width, size.height, n, quick ? 3 : repetitions);
      char ratio[32] = "";
      if (n == 5000)
        std::snprintf(ratio, sizeof(ratio), "%.0f×", size.opensplat_ms / row.iteration_ms);
      std::printf("| %d×%d | %d | %.2f | %.2f | %.2f | %.0f | %s | %.0f |\n", size.width,
                  size.height, n, row.forward_ms, row.backward_ms, row.iteration_ms,
                  1e3 / row.iteration_ms, ratio, row.peak_mb);
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace
}  // namespace mgso::splat

int main(int argc, char** argv) { return mgso::splat::Main(argc, argv); }
