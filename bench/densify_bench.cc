// Delaunay interpolation at 640×480 on a rendered office view: the full fill and the
// triangulation alone, per backend, for 2000 (a DSO keyframe) and 8000 (MGSO's densified
// keyframe) input points.

#include <map>
#include <vector>

#include <benchmark/benchmark.h>

#include "mgso/densify/delaunay_fill.h"
#include "mgso/odometry/front_end/pixel_selector.h"
#include "mgso/testing/odometry_test_util.h"

namespace mgso::densify {
namespace {

struct Fixture {
  ImageGradF level0;
  std::map<int, std::vector<DepthPixel>> points;  // by selection target
};

// The office scene's first frame and its selected pixels with true depth, built once.
const Fixture& Office() {
  static const Fixture fixture = [] {
    const odometry::testing::SyntheticScene scene("office", 640, 480, 10);
    const odometry::testing::SyntheticView view = scene.View(scene.TrajectoryPose(0));
    Fixture f;
    f.level0 = view.frame->pyramid.images[0];
    for (const int target : {2000, 8000}) {
      odometry::PixelSelector selector;
      for (const auto& p : selector.Select(view.frame->pyramid, target)) {
        const float z = view.depth(p.x, p.y);
        if (z > 0.05f) {
          f.points[target].push_back({static_cast<float>(p.x), static_cast<float>(p.y), 1 / z});
        }
      }
    }
    return f;
  }();
  return fixture;
}

TriangulationBackend BackendArg(const benchmark::State& state) {
  return state.range(0) == 0 ? TriangulationBackend::kOpenCv : TriangulationBackend::kCgal;
}

void SetLabel(benchmark::State& state, std::size_t points) {
  state.SetLabel(std::string(state.range(0) == 0 ? "opencv " : "cgal ") + std::to_string(points) +
                 " points");
}

void BM_DelaunayTriangles(benchmark::State& state) {
  const auto& points = Office().points.at(static_cast<int>(state.range(1)));
  const TriangulationBackend backend = BackendArg(state);
  for (auto _ : state) benchmark::DoNotOptimize(DelaunayTriangles(points, backend));
  SetLabel(state, points.size());
}

void BM_DelaunayFill(benchmark::State& state) {
  const Fixture& f = Office();
  const auto& points = f.points.at(static_cast<int>(state.range(1)));
  DelaunayFillOptions options;
  options.backend = state.range(0) == 0 ? "opencv" : "cgal";
  std::size_t filled = 0;
  for (auto _ : state) {
    const auto fill = DelaunayFill(points, f.level0, options);
    filled = fill.size();
    benchmark::DoNotOptimize(fill.data());
  }
  SetLabel(state, points.size());
  state.counters["filled"] = static_cast<double>(filled);
}

// Args: backend (0 OpenCV, 1 CGAL), selection target.
BENCHMARK(BM_DelaunayTriangles)->ArgsProduct({{0, 1}, {2000, 8000}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DelaunayFill)->ArgsProduct({{0, 1}, {2000, 8000}})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mgso::densify

BENCHMARK_MAIN();
