#pragma once
// Everything the viewer serves, in one place: a finished run's data (`mgso view`), or a live
// run's, grown from the run's messages (`mgso run --view`, system/live_updates.h).
//
// Threads: the HTTP server's handler threads read it (every public method is thread-safe
// and holds the lock only to copy out what a response needs; renders and image encoding run
// outside it); in live mode one ingest thread (LiveIngest) writes it. The run's own threads
// never touch it: they only offer messages to the LiveChannel.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "mgso/system/live_updates.h"
#include "mgso/viewer/map_versions.h"
#include "mgso/viewer/run_data.h"

namespace mgso::viewer {

class ViewerState {
 public:
  enum class Mode { kRun, kLive };
  // A finished run (frames may be null: no input frames, no ground truth).
  ViewerState(RunData run, std::unique_ptr<InputFrames> frames);
  // A live run about to start: its output folder (served as /run/), title and camera (the
  // map's undistorted pinhole).
  ViewerState(std::filesystem::path run_dir, std::string title,
              std::optional<PinholeCamera> camera);
  ~ViewerState();

  Mode mode() const { return mode_; }
  const std::filesystem::path& run_dir() const { return run_dir_; }

  // Live ingest (one thread).
  void Apply(system::LiveUpdate update);
  void MarkDone();  // the run has finished: event streams end after their last message

  // /api/... bodies (docs/viewer_api.md).
  nlohmann::json Info() const;
  nlohmann::json Trajectory(std::size_t since) const;
  std::optional<std::string> Points() const;
  std::string MapDelta(std::uint32_t since) const;
  std::string Metrics() const;
  // The newest stats; with `seen` (the sequence number of the last one a client got), waits
  // up to `timeout` for a newer one. *sequence receives the returned one's number.
  nlohmann::json WaitForStats(std::uint64_t seen, std::chrono::milliseconds timeout,
                              std::uint64_t* sequence) const;
  // Encoded images (".png" or ".jpg"), nullopt when there is none.
  std::optional<std::vector<std::uint8_t>> FrameRender(std::size_t k, const std::string& ext) const;
  std::optional<std::vector<std::uint8_t>> FrameInput(std::size_t k, const std::string& ext) const;
  std::optional<std::vector<std::uint8_t>> LiveFrameImage(const std::string& ext) const;
  std::optional<std::vector<std::uint8_t>> LiveRender(const std::string& ext) const;
  // Wakes every waiting event stream (the server is stopping).
  void WakeAll() const;

 private:
  struct Rates {
    double fps = 0.0;
    double iterations_per_s = 0.0;
  };
  Rates RatesLocked() const;
  nlohmann::json StatsLocked() const;

  const Mode mode_;
  std::filesystem::path run_dir_;
  std::unique_ptr<InputFrames> frames_;  // thread-safe itself
  mutable std::mutex mutex_;
  mutable std::condition_variable stats_changed_;
  // Under mutex_:
  std::string title_;
  std::optional<PinholeCamera> camera_;
  int map_segment_ = 0;
  std::vector<PoseRecord> estimate_;
  std::vector<PoseRecord> keyframes_;
  std::vector<PoseRecord> ground_truth_;
  std::optional<std::string> points_;
  std::shared_ptr<const splat::Gaussians> map_;
  MapVersions map_versions_;
  std::string metrics_ = "{}";
  system::LiveStats stats_;
  // Live rates are over the last two seconds or so (from the oldest of these samples); a
  // finished run's over its stream.
  std::deque<system::LiveStats> recent_stats_;
  std::optional<Rates> final_rates_;  // frozen once the run's totals came
  int map_iterations_ = 0;
  std::uint64_t stats_sequence_ = 1;
  bool done_ = false;
  // The newest tracked frame (live).
  std::optional<system::LiveFrame> latest_frame_;
};

// Live mode: the thread that takes the run's messages off its LiveChannel into the state,
// at the idle scheduling class (it only gets CPU time the run leaves).
class LiveIngest {
 public:
  LiveIngest(ViewerState& state, system::LiveChannel& channel);
  ~LiveIngest();  // Stop()
  // Takes what is still queued, marks the state done and joins.
  void Stop();

 private:
  ViewerState& state_;
  system::LiveChannel& channel_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace mgso::viewer
