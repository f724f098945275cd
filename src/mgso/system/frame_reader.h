#pragma once
// The reader of `mgso run`: reads the dataset's frames in order, undistorts them and builds
// their pyramids (odometry::FramePreparer), and hands each one on with the time it was
// released. In real-time mode frame i is released at start + (t_i − t_0) by the wall clock
// (or i / fps at a forced rate), as a camera would deliver it. Unreadable frames are
// reported, counted and skipped.
//
// Dataset playback in real time follows DSO's playback loop (main_dso_pangolin.cpp):
// - preload: every image is decoded before the clock starts, so that file decoding (PNG:
//   ~19 ms per 640x480 frame on a 2 GHz Xeon) does not compete with tracking; a camera
//   delivers decoded images too. Only for datasets of known size whose decoded frames fit in
//   max_preload_bytes (else read as they are due, with a warning).
// - the clock stands while the consumer initializes (`hold_clock` true) and is slower than
//   the frames: each frame is released once the previous one has been taken, and the time
//   the consumer was late moves the clock back (DSO resets its start time while the system
//   is not initialized), so the first frame after initialization is due at once. The time
//   the clock stood is reported (held_s). A frame is never released before it is due: a
//   consumer faster than the camera gets the frames at the camera's rate (DSO's player
//   hands them out as fast as they are taken, which on a fast machine plays the
//   initialization faster than real time).
//
// Owned by the reader thread (the caller's thread in deterministic mode); the counts are
// atomics the other threads read for the progress line.

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "mgso/io/dataset.h"
#include "mgso/odometry/front_end/frame.h"
#include "mgso/odometry/front_end/frame_preparer.h"
#include "mgso/system/config.h"

namespace mgso::system {

using FramePtr = std::shared_ptr<const odometry::PreparedFrame>;
using SteadyClock = std::chrono::steady_clock;

// A prepared frame and the moment it was released to the tracker (tracking latency is
// measured from there).
struct TimedFrame {
  FramePtr frame;
  SteadyClock::time_point released;
  // Real time with the clock held: release the frame once the consumer has taken the
  // previous one (it is due then), instead of dropping it when the queue is full.
  bool on_demand = false;
};

struct ReaderCounts {
  std::atomic<int> read{0};
  std::atomic<int> dropped{0};
  std::atomic<int> unreadable{0};
};

struct ReaderSettings {
  bool realtime = false;
  double fps = 0.0;                         // forced real-time rate; 0: the timestamps
  const std::atomic<bool>* stop = nullptr;  // checked before each frame
  // Real time only (see the header comment).
  bool preload = false;
  std::size_t max_preload_bytes = std::size_t{4} << 30;
  const std::atomic<bool>* hold_clock = nullptr;  // set by the consumer; null: never held
};

class FrameReader {
 public:
  // Returns false to stop reading.
  using Deliver = std::function<bool(TimedFrame)>;

  FrameReader(io::Dataset& dataset, const SystemConfig& config, ReaderSettings settings,
              ReaderCounts& counts);

  void Run(const Deliver& deliver);

  const odometry::FramePreparer& preparer() const { return preparer_; }
  // After Run: frames decoded before the clock started, and seconds the clock stood while
  // the consumer initialized.
  int preloaded() const { return preloaded_; }
  double held_s() const { return held_s_; }
  double preload_s() const { return preload_s_; }
  double preload_cpu_s() const { return preload_cpu_s_; }  // the reader thread's CPU time

 private:
  struct Range {
    int begin = 0;
    int end = -1;  // -1: a stream, read until it ends
  };
  Range FrameRange() const;
  // Decodes every frame of the range (unreadable ones counted and skipped); empty when the
  // decoded frames would exceed max_preload_bytes.
  std::vector<io::Frame> Preload(Range range);
  // The next frame to hand on, from `preloaded` or read now; nullopt at the end of a stream
  // or for an unreadable frame (`*unreadable` set).
  std::optional<io::Frame> Next(int index, std::vector<io::Frame>& preloaded, std::size_t* cursor,
                                bool* unreadable);

  io::Dataset& dataset_;
  const SystemConfig& config_;
  ReaderSettings settings_;
  const odometry::FramePreparer preparer_;
  ReaderCounts& counts_;
  int preloaded_ = 0;
  double held_s_ = 0.0;
  double preload_s_ = 0.0;
  double preload_cpu_s_ = 0.0;
};

}  // namespace mgso::system
