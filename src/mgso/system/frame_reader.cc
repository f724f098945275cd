#include "mgso/system/frame_reader.h"

#include <algorithm>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "mgso/io/open_dataset.h"
#include "mgso/util/error.h"
#include "mgso/util/timer.h"

namespace mgso::system {
namespace {

SteadyClock::duration Seconds(double s) {
  return std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(s));
}

}  // namespace

FrameReader::FrameReader(io::Dataset& dataset, const SystemConfig& config, ReaderSettings settings,
                         ReaderCounts& counts)
    : dataset_(dataset),
      config_(config),
      settings_(settings),
      preparer_(dataset.info()),
      counts_(counts) {}

FrameReader::Range FrameReader::FrameRange() const {
  io::RequireFirstFrameInside(dataset_, config_.first_frame, "first_frame");
  const int size = dataset_.size().value_or(-1);
  return {config_.first_frame, config_.last_frame < 0 ? size : std::min(size, config_.last_frame)};
}

std::vector<io::Frame> FrameReader::Preload(Range range) {
  const Camera& input = preparer_.undistorter().input();
  const std::size_t count =
      range.end > range.begin
          ? static_cast<std::size_t>((range.end - range.begin + config_.frame_step - 1) /
                                     config_.frame_step)
          : 0;
  const std::size_t bytes = count * static_cast<std::size_t>(input.width) * input.height * 3;
  if (bytes > settings_.max_preload_bytes) {
    spdlog::warn(
        "not preloading: {} frames need {:.1f} MiB decoded, more than run.preload_max_mb ({})",
        count, static_cast<double>(bytes) / (1 << 20), settings_.max_preload_bytes >> 20);
    return {};
  }
  Stopwatch watch;
  const double cpu_start = ThreadCpuSeconds();
  std::vector<io::Frame> frames;
  frames.reserve(count);
  for (int i = range.begin; i < range.end; i += config_.frame_step) {
    if (settings_.stop != nullptr && settings_.stop->load(std::memory_order_relaxed)) break;
    try {
      frames.push_back(dataset_.ReadFrame(i));
    } catch (const InputError& e) {
      spdlog::warn("skipping frame {}: {}", i, e.what());
      ++counts_.unreadable;
    }
  }
  preloaded_ = static_cast<int>(frames.size());
  preload_s_ = watch.ElapsedSeconds();
  preload_cpu_s_ = ThreadCpuSeconds() - cpu_start;
  spdlog::info("preloaded {} frames in {:.1f} s", preloaded_, preload_s_);
  return frames;
}

void FrameReader::Run(const Deliver& deliver) {
  const Range range = FrameRange();
  const double fps = settings_.fps > 0.0 ? settings_.fps : dataset_.info().fps;
  std::vector<io::Frame> preloaded;
  if (settings_.realtime && settings_.preload && range.end >= 0) preloaded = Preload(range);
  const bool from_memory = preloaded_ > 0;
  // Only a recorded sequence can wait for the consumer; a live stream goes on.
  const std::atomic<bool>* hold_clock = range.end >= 0 ? settings_.hold_clock : nullptr;
  std::size_t next_preloaded = 0;
  int next_index = range.begin;
  // The next frame in order; nullopt at the end (of the range, the preloaded frames, or a
  // stream). Unreadable frames are counted and skipped.
  auto next_frame = [&]() -> std::optional<io::Frame> {
    if (from_memory) {
      if (next_preloaded == preloaded.size()) return std::nullopt;
      return std::move(preloaded[next_preloaded++]);
    }
    for (; range.end < 0 || next_index < range.end; next_index += config_.frame_step) {
      try {
        io::Frame frame = dataset_.ReadFrame(next_index);
        next_index += config_.frame_step;
        return frame;
      } catch (const InputError& e) {
        if (range.end < 0) return std::nullopt;  // the end of a stream
        spdlog::warn("skipping frame {}: {}", next_index, e.what());
        ++counts_.unreadable;
      }
    }
    return std::nullopt;
  };

  std::optional<double> first_timestamp;
  int released_count = 0;
  SteadyClock::time_point start = SteadyClock::now();
  for (;;) {
    if (settings_.stop != nullptr && settings_.stop->load(std::memory_order_relaxed)) break;
    std::optional<io::Frame> frame = next_frame();
    if (!frame) break;
    ++counts_.read;
    FramePtr prepared = std::make_shared<odometry::PreparedFrame>(preparer_.Prepare(*frame));
    // Latency counts from the moment a camera would have delivered the frame (its due time
    // in real time, so that a late read or preparation counts too), else from now.
    TimedFrame timed{std::move(prepared), SteadyClock::now()};
    if (!settings_.realtime) {
      if (!deliver(std::move(timed))) break;
      continue;
    }
    // Due at the frame's offset in the sequence: its timestamps, or the count of frames at
    // a forced --fps. Never released before it is due, held clock or not.
    if (!first_timestamp) first_timestamp = frame->timestamp;
    const double offset_s =
        settings_.fps > 0.0 ? released_count / fps : frame->timestamp - *first_timestamp;
    ++released_count;
    const SteadyClock::time_point due = start + Seconds(offset_s);
    std::this_thread::sleep_until(due);
    timed.released = due;
    const bool held = hold_clock != nullptr && hold_clock->load(std::memory_order_acquire);
    timed.on_demand = held;
    if (!deliver(std::move(timed))) break;
    if (held) {
      // The consumer took the frame when it was ready for it: however late that was, the
      // clock stood meanwhile (DSO resets its start time until it is initialized).
      const SteadyClock::duration late = SteadyClock::now() - due;
      if (late > SteadyClock::duration::zero()) {
        start += late;
        held_s_ += std::chrono::duration<double>(late).count();
      }
    }
  }
}

}  // namespace mgso::system
