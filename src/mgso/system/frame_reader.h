#pragma once
// The reader of `mgso run`: reads the dataset's frames in order, undistorts them and builds
// their pyramids (odometry::FramePreparer), and hands each one on with the time it was
// released. In real-time mode frame i is released at start + (t_i − t_0) by the wall clock
// (or i / fps at a forced rate), as a camera would deliver it. Unreadable frames are
// reported, counted and skipped.
//
// Owned by the reader thread (the caller's thread in deterministic mode); the counts are
// atomics the other threads read for the progress line.

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>

#include "mgso/io/dataset.h"
#include "mgso/odometry/frame.h"
#include "mgso/odometry/frame_preparer.h"
#include "mgso/system/config.h"

namespace mgso::system {

using FramePtr = std::shared_ptr<const odometry::PreparedFrame>;
using SteadyClock = std::chrono::steady_clock;

// A prepared frame and the moment it was released to the tracker (tracking latency is
// measured from there).
struct TimedFrame {
  FramePtr frame;
  SteadyClock::time_point released;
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
};

class FrameReader {
 public:
  // Returns false to stop reading.
  using Deliver = std::function<bool(TimedFrame)>;

  FrameReader(io::Dataset& dataset, const SystemConfig& config, ReaderSettings settings,
              ReaderCounts& counts);

  void Run(const Deliver& deliver);

  const odometry::FramePreparer& preparer() const { return preparer_; }

 private:
  io::Dataset& dataset_;
  const SystemConfig& config_;
  ReaderSettings settings_;
  const odometry::FramePreparer preparer_;
  ReaderCounts& counts_;
};

}  // namespace mgso::system
