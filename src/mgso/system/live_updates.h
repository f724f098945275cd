#pragma once
// What a running system tells a live observer (the browser viewer, `mgso run --view`): value
// messages through one bounded queue that the run's threads only ever try to fill. A
// producer never waits: it moves a message in when the queue has room and nobody holds its
// lock (BoundedQueue::TryMoveIn), and otherwise drops it and counts. So an observer that
// falls behind, or a queue nobody empties, costs the run at most a failed try per message.
//
// Producers and what each sends (slam_threaded.cc, slam_inline.cc):
//   tracking  a LiveFrame per frame it tracked (pose, and its undistorted colour image as a
//             shared immutable image, no copy), a LiveStats at most every stats_period_s;
//   mapping   a LiveMap (a copy of the current segment's map with its Gaussians' stable
//             ids, mapping::Mapper::Ids) at most every map_period_s; the copy is made before
//             the offer (a few MB, once a period) and dropped when the queue is full.
// The observer owns everything it takes out.

#include <atomic>
#include <cstdint>
#include <memory>
#include <variant>
#include <vector>

#include "mgso/geometry/se3.h"
#include "mgso/image/image.h"
#include "mgso/splat/gaussians.h"
#include "mgso/util/bounded_queue.h"

namespace mgso::system {

struct LiveFrame {
  int frame_id = 0;
  double timestamp = 0.0;
  int segment = 0;
  bool is_keyframe = false;
  SE3d world_from_cam;                   // at tracking time
  std::shared_ptr<const ImageRgb8> rgb;  // undistorted, as tracked (shared, never written)
};

struct LiveStats {
  int frames_read = 0;  // decoded so far
  int tracked = 0;      // handed to the tracker
  int dropped = 0;      // real time: skipped, the tracker was behind
  int keyframes = 0;
  int gaussians = 0;       // of the output map
  int iterations = 0;      // mapping iterations so far
  int shed_level = 0;      // load_shedding.h
  double elapsed_s = 0.0;  // since the stream started
  // The run's totals after the stream: counts only (elapsed_s is not set; rates keep their
  // last values).
  bool totals = false;
};

struct LiveMap {
  int segment = -1;
  int iterations = 0;
  splat::Gaussians map;
  std::vector<std::uint32_t> ids;  // one per row of map
};

using LiveUpdate = std::variant<LiveFrame, LiveStats, LiveMap>;

// The channel from a run to its observer. The observer pops from `queue`; producers call
// the Offer functions.
struct LiveChannel {
  explicit LiveChannel(std::size_t capacity = 64) : queue(capacity) {}

  // True when a message of this kind is due (its period has passed since the last one
  // offered); the producer then builds it and offers it. (No look at the queue: its lock
  // may be held by the observer's low-priority thread.)
  bool MapDue(double now_s) const { return Due(now_s, last_map_s_, map_period_s); }
  bool StatsDue(double now_s) const { return Due(now_s, last_stats_s_, stats_period_s); }

  // Never blocks. Returns false (and counts) when the message was dropped.
  bool Offer(LiveUpdate update, double now_s) {
    if (std::holds_alternative<LiveMap>(update)) last_map_s_.store(now_s);
    if (std::holds_alternative<LiveStats>(update)) last_stats_s_.store(now_s);
    if (queue.TryMoveIn(update)) return true;
    dropped.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  BoundedQueue<LiveUpdate> queue;
  double map_period_s = 1.0;
  double stats_period_s = 0.25;
  std::atomic<int> dropped{0};

 private:
  bool Due(double now_s, const std::atomic<double>& last, double period) const {
    return now_s - last.load() >= period;
  }
  std::atomic<double> last_map_s_{-1e300};
  std::atomic<double> last_stats_s_{-1e300};
};

}  // namespace mgso::system
