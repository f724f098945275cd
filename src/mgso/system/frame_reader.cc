#include "mgso/system/frame_reader.h"

#include <algorithm>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "mgso/util/error.h"

namespace mgso::system {

FrameReader::FrameReader(io::Dataset& dataset, const SystemConfig& config, ReaderSettings settings,
                         ReaderCounts& counts)
    : dataset_(dataset),
      config_(config),
      settings_(settings),
      preparer_(dataset.info()),
      counts_(counts) {}

void FrameReader::Run(const Deliver& deliver) {
  const int size = dataset_.size().value_or(-1);
  const int end = config_.last_frame < 0 ? size : std::min(size, config_.last_frame);
  const double fps = settings_.fps > 0.0 ? settings_.fps : dataset_.info().fps;
  std::optional<double> first_timestamp;
  int released_count = 0;
  const SteadyClock::time_point start = SteadyClock::now();
  for (int i = config_.first_frame; end < 0 || i < end; i += config_.frame_step) {
    if (settings_.stop != nullptr && settings_.stop->load(std::memory_order_relaxed)) break;
    io::Frame frame;
    try {
      frame = dataset_.ReadFrame(i);
    } catch (const InputError& e) {
      if (end < 0) break;  // the end of a stream
      spdlog::warn("skipping frame {}: {}", i, e.what());
      ++counts_.unreadable;
      continue;
    }
    ++counts_.read;
    FramePtr prepared = std::make_shared<odometry::PreparedFrame>(preparer_.Prepare(frame));
    // Latency counts from the moment a camera would have delivered the frame (its due time
    // in real time, so that a late read or preparation counts too), else from now.
    SteadyClock::time_point released = SteadyClock::now();
    if (settings_.realtime) {
      // Due at the frame's offset in the sequence: its timestamps, or the count of frames
      // at a forced --fps.
      if (!first_timestamp) first_timestamp = frame.timestamp;
      const double offset_s =
          settings_.fps > 0.0 ? released_count / fps : frame.timestamp - *first_timestamp;
      ++released_count;
      const SteadyClock::time_point due = start + std::chrono::duration_cast<SteadyClock::duration>(
                                                      std::chrono::duration<double>(offset_s));
      std::this_thread::sleep_until(due);
      released = due;
    }
    if (!deliver({std::move(prepared), released})) break;
  }
}

}  // namespace mgso::system
