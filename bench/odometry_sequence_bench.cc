// Per-frame time of the whole odometry on the default synthetic sequence (room, 300 frames,
// 640×480, 30 fps), deterministic single-thread mode, and the same with the window
// optimization in its own thread. Frames are rendered and prepared before timing.
// Prints a table (Markdown) for docs/odometry.md.
//
//   build/bin/mgso_odometry_sequence_bench [--frames N]

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <vector>

#include "mgso/odometry/front_end/frame_preparer.h"
#include "mgso/odometry/odometry.h"
#include "mgso/synth/synthetic_dataset.h"
#include "mgso/util/timer.h"

namespace mgso {
namespace {

struct Run {
  std::vector<double> frame_ms;
  TimingStats timing;
  odometry::OdometryStats stats;
  double mean_active_points = 0.0;
};

Run RunOnce(const std::vector<std::shared_ptr<odometry::PreparedFrame>>& frames, bool threaded) {
  odometry::Odometry odo(odometry::OdometryOptions{}, odometry::PhotometricMode::kFree, threaded);
  std::vector<odometry::OdometryEvent> events;
  Run run;
  double points = 0;
  int point_samples = 0;
  for (const auto& frame : frames) {
    Stopwatch watch;
    odo.AddFrame(frame, &events);
    run.frame_ms.push_back(watch.ElapsedMs());
    for (const auto& e : events) {
      if (const auto* update = std::get_if<odometry::WindowUpdateEvent>(&e)) {
        int active = 0;
        for (const auto& kf : update->keyframes) {
          for (const auto& p : kf.points) {
            active += p.source == odometry::KeyframePoint::Source::kActive ? 1 : 0;
          }
        }
        points += active;
        ++point_samples;
      }
    }
    events.clear();
  }
  odo.Finish(&events);
  run.timing = odo.timing();
  run.stats = odo.stats();
  run.mean_active_points = point_samples > 0 ? points / point_samples : 0.0;
  return run;
}

double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * v.size()))];
}

double TotalMs(const TimingStats& t, const char* name) {
  const TimingEntry* e = t.Find(name);
  return e ? e->total_ms : 0.0;
}

}  // namespace
}  // namespace mgso

int main(int argc, char** argv) {
  using namespace mgso;
  int frames = 300;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--frames") == 0) frames = std::atoi(argv[i + 1]);
  }
  synth::SynthOptions options;
  options.frames = frames;
  synth::SyntheticDataset dataset(options);
  const odometry::FramePreparer preparer(dataset.info());
  std::vector<std::shared_ptr<odometry::PreparedFrame>> prepared;
  for (int i = 0; i < frames; ++i) {
    prepared.push_back(
        std::make_shared<odometry::PreparedFrame>(preparer.Prepare(dataset.ReadFrame(i))));
  }

  std::printf(
      "| mode | frames | keyframes | mean active points | ms/frame mean | p50 | p95 | max | "
      "tracking ms/frame | keyframe work ms/frame (amortized) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const bool threaded : {false, true}) {
    const Run run = RunOnce(prepared, threaded);
    const double n = static_cast<double>(run.frame_ms.size());
    const double mean = std::accumulate(run.frame_ms.begin(), run.frame_ms.end(), 0.0) / n;
    const double track = (TotalMs(run.timing, "track") + TotalMs(run.timing, "initialize")) / n;
    const double keyframe =
        (TotalMs(run.timing, "keyframe") + TotalMs(run.timing, "non_keyframe")) / n;
    std::printf("| %s | %d | %d | %.0f | %.2f | %.2f | %.2f | %.1f | %.2f | %.2f |\n",
                threaded ? "window optimization thread" : "deterministic, one thread",
                static_cast<int>(n), run.stats.keyframes, run.mean_active_points, mean,
                Percentile(run.frame_ms, 0.5), Percentile(run.frame_ms, 0.95),
                Percentile(run.frame_ms, 1.0), track, keyframe);
    if (!threaded) {
      std::printf("\nper step (deterministic):\n\n%s\n", run.timing.Summary().c_str());
    }
  }
  return 0;
}
