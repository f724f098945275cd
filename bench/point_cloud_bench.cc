// The MGSO point cloud per points.mode on the synthetic sequences (640×480, 30 fps), against
// their ground-truth depth: points per keyframe, median relative depth error per source (on
// planar regions too), coverage of 16×16 cells; and the time the extra points and the
// interpolation take per keyframe, beside the window optimization and the tracking (which
// they must not slow: they run on the window optimization's thread, and the trajectory is
// the same in every mode). Deterministic runs (one thread), so the times add up per
// keyframe. Prints Markdown tables for docs/densify.md.
//
//   build/bin/mgso_point_cloud_bench [--frames N] [--scenes room,office]
//       [--modes dso,extra,full,dso/2] [--set key=value]... [--dump DIR]
//
// --dump writes every 5th keyframe's image with its points drawn by source.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mgso/eval/point_cloud_quality.h"
#include "mgso/image/image_io.h"
#include "mgso/odometry/front_end/frame_preparer.h"
#include "mgso/synth/synthetic_dataset.h"
#include "mgso/system/odometry_run.h"
#include "mgso/util/options.h"

namespace mgso {
namespace {

struct ModeRun {
  std::string label;
  eval::PointCloudQuality quality;
  system::OdometryRunResult run;
  double ate_percent = 0.0;
};

// A keyframe's image with its points drawn by source (active/marginalized red, extra green,
// interpolated blue), for looking at where the cloud has holes.
void DumpKeyframe(const std::string& dir, const std::string& label,
                  const odometry::KeyframeFinalEvent& event, synth::SyntheticDataset& dataset) {
  ImageRgb8 image = dataset.ReadFrame(event.frame_id).rgb;
  for (const odometry::KeyframePoint& p : event.points) {
    const int x = static_cast<int>(p.u + 0.5f);
    const int y = static_cast<int>(p.v + 0.5f);
    if (x < 0 || y < 0 || x >= image.width() || y >= image.height()) continue;
    const int s = static_cast<int>(p.source);
    const std::array<std::uint8_t, 3> colour = s <= 1   ? std::array<std::uint8_t, 3>{255, 0, 0}
                                               : s == 2 ? std::array<std::uint8_t, 3>{0, 255, 0}
                                                        : std::array<std::uint8_t, 3>{0, 0, 255};
    for (int c = 0; c < 3; ++c) image(x, y, c) = colour[c];
  }
  WriteImage(dir + "/" + label + "_kf" + std::to_string(event.keyframe_id) + ".png", image);
}

ModeRun RunMode(const std::string& scene, int frames, const std::string& mode, double keep_fraction,
                const std::vector<std::string>& overrides, const std::string& dump_dir) {
  synth::SynthOptions options;
  options.scene = scene;
  options.frames = frames;
  synth::SyntheticDataset dataset(options);
  system::SystemConfig config;
  ApplyOverrides(config, overrides);
  config.points.mode = mode;
  config.points.keep_fraction = keep_fraction;
  const PinholeCamera camera = odometry::FramePreparer(dataset.info()).camera();
  eval::PointCloudQualityAccumulator accumulator(camera);
  ModeRun result;
  result.label = scene + " " + mode +
                 (keep_fraction < 1.0 ? " ×" + std::to_string(keep_fraction).substr(0, 4) : "");
  result.run = system::RunOdometry(dataset, config, /*deterministic=*/true, nullptr,
                                   [&](const odometry::KeyframeFinalEvent& event) {
                                     accumulator.Add(event, *dataset.ReadDepth(event.frame_id));
                                     if (!dump_dir.empty() && event.keyframe_id % 5 == 0) {
                                       DumpKeyframe(dump_dir, scene + "_" + mode, event, dataset);
                                     }
                                   });
  result.quality = accumulator.Result();
  nlohmann::json metrics;
  system::AddTrajectoryMetrics(result.run.trajectory, dataset.ground_truth(), 0.01, &metrics);
  result.ate_percent = metrics.value("ate_percent_of_path", 100.0);
  return result;
}

double MeanMs(const TimingStats& timing, const std::string& key) {
  const auto* entry = timing.Find(key);
  return entry == nullptr ? 0.0 : entry->total_ms / std::max(1, entry->count);
}

double TotalMs(const TimingStats& timing, const std::string& key) {
  const auto* entry = timing.Find(key);
  return entry == nullptr ? 0.0 : entry->total_ms;
}

void PrintTimes(const std::vector<ModeRun>& runs) {
  std::printf(
      "\n| run | keyframes | extra points ms/kf | interpolation ms/kf | window optimization "
      "ms/kf | mapping thread ms/kf | tracking ms/frame | ATE %% |\n"
      "|---|---|---|---|---|---|---|---|\n");
  for (const ModeRun& r : runs) {
    const TimingStats& t = r.run.timing;
    const double kf = std::max(1, r.run.stats.keyframes);
    const double extra = (TotalMs(t, "points_trace") + TotalMs(t, "points_keyframe") +
                          TotalMs(t, "points_finalize")) /
                         kf;
    const double interpolation = (TotalMs(t, "points_update") + TotalMs(t, "points_final")) / kf;
    const double mapping = (TotalMs(t, "keyframe") + TotalMs(t, "non_keyframe")) / kf;
    std::printf("| %s | %d | %.1f | %.1f | %.1f | %.1f | %.2f | %.3f |\n", r.label.c_str(),
                r.run.stats.keyframes, extra, interpolation, MeanMs(t, "window_optimization"),
                mapping, MeanMs(t, "track"), r.ate_percent);
  }
}

}  // namespace
}  // namespace mgso

int main(int argc, char** argv) {
  int frames = 300;
  std::string dump_dir;
  std::vector<std::string> overrides;
  std::vector<std::string> modes = {"dso", "extra", "full", "dso/2"};
  std::vector<std::string> scenes = {"room", "office"};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--modes") == 0 && i + 1 < argc) {
      modes.clear();
      std::stringstream list(argv[++i]);
      for (std::string m; std::getline(list, m, ',');) modes.push_back(m);
    } else if (std::strcmp(argv[i], "--set") == 0 && i + 1 < argc) {
      overrides.emplace_back(argv[++i]);
    } else if (std::strcmp(argv[i], "--dump") == 0 && i + 1 < argc) {
      dump_dir = argv[++i];
    } else if (std::strcmp(argv[i], "--scenes") == 0 && i + 1 < argc) {
      scenes.clear();
      std::stringstream list(argv[++i]);
      for (std::string s; std::getline(list, s, ',');) scenes.push_back(s);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--frames N] [--scenes room,office] [--modes dso,extra,full,dso/2]\n"
                   "       [--set key=value]... [--dump DIR]\n",
                   argv[0]);
      return 2;
    }
  }
  using mgso::ModeRun;
  std::vector<ModeRun> runs;
  for (const std::string& scene : scenes) {
    for (const std::string& mode : modes) {
      // "dso/2": the paper's "halved" ablation (mode dso, keep_fraction 0.5).
      const bool halved = mode == "dso/2";
      runs.push_back(mgso::RunMode(scene, frames, halved ? "dso" : mode, halved ? 0.5 : 1.0,
                                   overrides, halved ? "" : dump_dir));
    }
  }
  std::vector<std::pair<std::string, mgso::eval::PointCloudQuality>> rows;
  for (const ModeRun& r : runs) rows.emplace_back(r.label, r.quality);
  std::printf("%d frames per sequence, 640x480, deterministic\n\n%s", frames,
              mgso::eval::FormatPointCloudQuality(rows).c_str());
  mgso::PrintTimes(runs);
  return 0;
}
