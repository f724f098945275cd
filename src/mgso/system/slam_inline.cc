// The inline (deterministic) runner of `mgso run`: reader, odometry and mapper take turns
// in the caller's thread, with run.iterations_per_frame training iterations after each
// frame, so that a run repeats bit for bit whatever the machine's load.

#include <algorithm>

#include "mgso/system/slam_runners.h"

namespace mgso::system::detail {

void RunInline(SlamParts& parts, ProgressReporter* progress) {
  SlamRunResult& result = parts.result;
  MapperProgress mapper_progress;
  std::vector<odometry::OdometryEvent> out;
  auto handle_events = [&] {
    parts.CollectPoints(out);
    for (const odometry::OdometryEvent& event : out) parts.mapper.Handle(event);
    out.clear();
  };
  const double cpu_start = ThreadCpuSeconds();
  Stopwatch stream;
  parts.reader.Run([&](TimedFrame timed) {
    if (parts.Stopped()) return false;
    Stopwatch busy;
    const int frame_id = timed.frame->id;
    const double timestamp = timed.frame->timestamp;
    const FramePtr frame = parts.options.live != nullptr ? timed.frame : nullptr;
    parts.odometry.AddFrame(std::move(timed.frame), &out);
    parts.OfferLiveFrame(out, frame);
    handle_events();
    const double ms = busy.ElapsedMs();
    result.tracking_s += 1e-3 * ms;
    parts.latencies.push_back({frame_id, timestamp, ms, false});
    ++result.frames_tracked_in;
    for (int k = 0; k < parts.config.run.iterations_per_frame; ++k) parts.mapper.TrainStep();
    mapper_progress.Publish(parts.mapper);
    parts.OfferLiveMap(parts.mapper);
    parts.OfferLiveStats(0, mapper_progress.iterations.load(), mapper_progress.gaussians.load());
    if (progress != nullptr) {
      const double rate =
          mapper_progress.iterations.load() / std::max(1e-3, stream.ElapsedSeconds());
      progress->Update(result.frames_tracked_in, ProgressText(parts, mapper_progress, rate, 0));
    }
    return true;
  });
  parts.odometry.Finish(&out);
  handle_events();
  result.stream_s = stream.ElapsedSeconds();
  // One thread does everything here: its time is the tracking thread's.
  result.cpu.tracking_s = ThreadCpuSeconds() - cpu_start;
  RunFinalIterations(parts, /*render_threads=*/-1);  // the configured count: bit for bit
}

}  // namespace mgso::system::detail
