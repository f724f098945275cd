// Costs of the online mapper at 640×480 on the synthetic room (both cores), for
// docs/mapping.md: a keyframe's insertion (Gaussian pyramid), one seeding pass (alpha at
// 1/4 resolution, candidate test, neighbour scales) against maps of growing size, and one
// training iteration at each pyramid level with about 50k Gaussians. Prints Markdown.
//
//   build/bin/mgso_mapping_bench [--frames N]

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "mgso/mapping/mapper.h"
#include "mgso/mapping/seeding.h"
#include "mgso/synth/sequence.h"
#include "mgso/testing/synth_test_util.h"
#include "mgso/util/timer.h"

namespace mgso::mapping {
namespace {

struct Frame {
  SE3d world_from_cam;
  std::shared_ptr<const ImageRgb8> rgb;
  ImageF depth;
};

// Points on a grid of `stride` pixels with their true inverse depth (an odometry's
// keyframe points, MGSO-dense at stride 4: ~19k at 640×480).
std::vector<odometry::KeyframePoint> GridPoints(const Frame& frame, int stride) {
  std::vector<odometry::KeyframePoint> points;
  for (int y = 0; y < frame.rgb->height(); y += stride) {
    for (int x = 0; x < frame.rgb->width(); x += stride) {
      const float z = frame.depth(x, y);
      if (!(z > 0.05f)) continue;
      odometry::KeyframePoint p;
      p.u = static_cast<float>(x);
      p.v = static_cast<float>(y);
      p.idepth = 1.0f / z;
      for (int c = 0; c < 3; ++c) {
        p.rgb[static_cast<std::size_t>(c)] = (*frame.rgb)(x, y, c) / 255.0f;
      }
      points.push_back(p);
    }
  }
  return points;
}

odometry::KeyframeEvent KeyframeEvent(const Frame& frame, int id,
                                      std::vector<odometry::KeyframePoint> points) {
  odometry::KeyframeEvent event;
  event.keyframe_id = id;
  event.world_from_cam = frame.world_from_cam;
  event.rgb = frame.rgb;
  event.points = std::move(points);
  return event;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

void SeedingTable(const std::vector<Frame>& frames, const PinholeCamera& camera) {
  std::printf("\n| map Gaussians | points | alpha render ms | pass ms | seeded |\n");
  std::printf("|---|---|---|---|---|\n");
  MapperOptions options;
  const Seeder seeder(options.seeding, camera);
  splat::Renderer renderer;
  // Maps of growing size: the first keyframe's points at decreasing strides.
  for (const int map_stride : {0, 6, 3, 2}) {
    splat::Gaussians map;
    if (map_stride > 0) {
      SeedMask mask(camera.width, camera.height);
      map = seeder
                .Seed(map, frames[0].world_from_cam, GridPoints(frames[0], map_stride),
                      SeedPass::kFinal, &mask, &renderer)
                .gaussians;
    }
    for (const int stride : {8, 4}) {
      std::vector<double> render_ms, total_ms;
      int seeded = 0;
      int points = 0;
      for (std::size_t k = 1; k < frames.size(); ++k) {
        const std::vector<odometry::KeyframePoint> p = GridPoints(frames[k], stride);
        SeedMask mask(camera.width, camera.height);
        const SeedPassResult result =
            seeder.Seed(map, frames[k].world_from_cam, p, SeedPass::kFinal, &mask, &renderer);
        render_ms.push_back(result.stats.render_ms);
        total_ms.push_back(result.stats.total_ms);
        seeded += result.stats.seeded;
        points += static_cast<int>(p.size());
      }
      const auto n = static_cast<int>(frames.size()) - 1;
      std::printf("| %d | %d | %.2f | %.2f | %d |\n", map.size(), points / n, Median(render_ms),
                  Median(total_ms), seeded / n);
    }
  }
}

void TrainingTable(const std::vector<Frame>& frames, const PinholeCamera& camera) {
  MapperOptions options;
  options.trainer.densification.interval = 1000000;  // a fixed map size while timing
  options.pyramid.sub_level_uses = {20, 20};
  options.sampling.new_keyframe_uses = 0;
  options.seeding.alpha_threshold = 1.0;  // seed every point: ~55k Gaussians from 3 frames
  Mapper mapper(options, camera);
  for (std::size_t k = 0; k < 3 && k < frames.size(); ++k) {
    mapper.Handle(KeyframeEvent(frames[k], static_cast<int>(k), GridPoints(frames[k], 4)));
  }
  // Warm-up: one use of each keyframe at its coarsest level.
  for (int i = 0; i < 3; ++i) mapper.TrainStep();
  const int steps_per_level = 3 * 20;
  for (int i = 0; i < 3 * 40 - 3 + steps_per_level; ++i) mapper.TrainStep();
  std::printf("\n%d Gaussians\n\n| level | size | iterations | ms per iteration |\n",
              mapper.num_gaussians());
  std::printf("|---|---|---|---|\n");
  for (int level = 2; level >= 0; --level) {
    const TimingEntry* entry = mapper.timing().Find("train.level" + std::to_string(level));
    if (entry == nullptr) continue;
    std::printf("| %d | %dx%d | %d | %.2f |\n", level, camera.width >> level,
                camera.height >> level, entry->count, entry->MeanMs());
  }
  const TimingStats stages = mapper.TrainerTiming();
  std::printf("\ntrainer stages, mean over all levels:");
  for (const auto& [name, entry] : stages.entries())
    std::printf(" %s %.2f ms", name.c_str(), entry.MeanMs());
  std::printf("\n");
  const TimingEntry* insert = mapper.timing().Find("event.keyframe");
  std::printf("\nkeyframe insertion (Gaussian pyramid): %.2f ms\n", insert->MeanMs());
}

// An odometry-like event stream (new keyframe with 200 points, window update with the
// window's points, final event on leaving a window of 5) with `steps` training iterations
// after each keyframe: seeding cost per keyframe with the map it meets in practice.
void ReplayTable(const std::vector<Frame>& frames, const PinholeCamera& camera, int steps) {
  Mapper mapper(MapperOptions(), camera);
  std::vector<std::vector<odometry::KeyframePoint>> points;
  std::vector<int> window;
  Stopwatch watch;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const int id = static_cast<int>(k);
    points.push_back(GridPoints(frames[k], 4));
    mapper.Handle(KeyframeEvent(frames[k], id, {points[k].begin(), points[k].begin() + 200}));
    window.push_back(id);
    odometry::WindowUpdateEvent update;
    for (const int w : window) {
      const auto wk = static_cast<std::size_t>(w);
      update.keyframes.push_back({w, frames[wk].world_from_cam, points[wk], {}});
    }
    mapper.Handle(update);
    if (window.size() > 5) {
      const auto leaving = static_cast<std::size_t>(window.front());
      window.erase(window.begin());
      mapper.Handle(odometry::KeyframeFinalEvent{
          static_cast<int>(leaving), 0, frames[leaving].world_from_cam, points[leaving], -1, {}});
    }
    for (int i = 0; i < steps; ++i) mapper.TrainStep();
  }
  const MapperStats stats = mapper.stats();
  const TimingEntry* render = mapper.timing().Find("seed.render_alpha");
  const auto n = static_cast<double>(frames.size());
  std::printf(
      "\nreplay: %zu keyframes, %d iterations after each: %d passes (%.1f per keyframe), "
      "%lld seeded of %lld considered, seeding %.2f ms per keyframe (%.2f ms per pass, "
      "alpha render %.2f ms), %d Gaussians at the end, %.1f s in all\n",
      frames.size(), steps, stats.seeding_passes, stats.seeding_passes / n, stats.gaussians_seeded,
      stats.points_considered, stats.seeding_ms / n, stats.seeding_ms / stats.seeding_passes,
      render == nullptr ? 0.0 : render->MeanMs(), stats.output_gaussians, watch.ElapsedSeconds());
}

}  // namespace
}  // namespace mgso::mapping

int main(int argc, char** argv) {
  using namespace mgso;
  int count = 9;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--frames") == 0) count = std::max(2, std::atoi(argv[i + 1]));
  }
  synth::SynthOptions options;
  options.frames = 300;
  options.seed = 3;
  options.quality = synth::testing::FastQuality();
  const synth::SequenceGenerator generator(options);
  std::vector<mapping::Frame> frames;
  for (int k = 0; k < count; ++k) {
    synth::SynthFrame frame = generator.RenderFrame(12 * k);
    frames.push_back({frame.world_from_cam, std::make_shared<const ImageRgb8>(frame.rgb),
                      std::move(frame.depth)});
  }
  std::printf("640x480, %d keyframes 12 frames apart\n", count);
  mapping::SeedingTable(frames, generator.camera());
  mapping::TrainingTable(frames, generator.camera());
  mapping::ReplayTable(frames, generator.camera(), 10);
  return 0;
}
