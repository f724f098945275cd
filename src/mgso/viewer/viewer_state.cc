#include "mgso/viewer/viewer_state.h"

#include <algorithm>
#include <numeric>

#include "mgso/image/image_io.h"
#include "mgso/system/run_outputs.h"
#include "mgso/util/thread_priority.h"

namespace mgso::viewer {
using nlohmann::json;

namespace {

std::vector<std::uint32_t> RowIds(int n) {
  std::vector<std::uint32_t> ids(static_cast<std::size_t>(n));
  std::iota(ids.begin(), ids.end(), 0u);
  return ids;
}

}  // namespace

ViewerState::ViewerState(RunData run, std::unique_ptr<InputFrames> frames)
    : mode_(Mode::kRun),
      run_dir_(run.dir),
      frames_(std::move(frames)),
      title_(std::move(run.title)),
      camera_(run.camera),
      map_segment_(run.map_segment),
      estimate_(std::move(run.estimate)),
      keyframes_(std::move(run.keyframes)),
      ground_truth_(std::move(run.ground_truth)),
      map_(std::move(run.map)),
      metrics_(std::move(run.metrics_json)),
      stats_(run.stats),
      done_(true) {
  if (!run.points.empty()) points_ = PointsBinary(run.points);
  if (map_ != nullptr) map_versions_.Update(*map_, RowIds(map_->size()));
}

ViewerState::ViewerState(std::filesystem::path run_dir, std::string title,
                         std::optional<PinholeCamera> camera)
    : mode_(Mode::kLive),
      run_dir_(std::move(run_dir)),
      title_(std::move(title)),
      camera_(camera),
      map_segment_(-1) {}

ViewerState::~ViewerState() = default;

void ViewerState::Apply(system::LiveUpdate update) {
  std::unique_lock lock(mutex_);
  if (auto* frame = std::get_if<system::LiveFrame>(&update)) {
    const PoseRecord pose{frame->timestamp, frame->segment, frame->world_from_cam};
    estimate_.push_back(pose);
    if (frame->is_keyframe) keyframes_.push_back(pose);
    latest_frame_ = std::move(*frame);
  } else if (auto* stats = std::get_if<system::LiveStats>(&update)) {
    if (stats->totals) {  // counts only: the rates stay those of the stream's end
      const Rates rates = RatesLocked();
      final_rates_ = rates;
      const int shed_level = stats_.shed_level;
      stats_ = *stats;
      stats_.shed_level = shed_level;
      ++stats_sequence_;
      lock.unlock();
      stats_changed_.notify_all();
      return;
    }
    stats_ = *stats;
    recent_stats_.push_back(*stats);
    while (recent_stats_.size() > 2 && stats->elapsed_s - recent_stats_[1].elapsed_s >= 2.0) {
      recent_stats_.pop_front();
    }
    ++stats_sequence_;
    lock.unlock();
    stats_changed_.notify_all();
  } else if (auto* live_map = std::get_if<system::LiveMap>(&update)) {
    // Diff outside the lock would need a copy of the versions; the diff is the ingest
    // thread's work and handlers wait for it at most one snapshot's time.
    const bool other_segment = live_map->segment != map_segment_;
    map_segment_ = live_map->segment;
    map_iterations_ = live_map->iterations;
    map_versions_.Update(live_map->map, live_map->ids, other_segment && map_ != nullptr);
    map_ = std::make_shared<const splat::Gaussians>(std::move(live_map->map));
  }
}

void ViewerState::MarkDone() {
  {
    std::lock_guard lock(mutex_);
    done_ = true;
    ++stats_sequence_;
  }
  stats_changed_.notify_all();
}

void ViewerState::WakeAll() const { stats_changed_.notify_all(); }

json ViewerState::Info() const {
  std::lock_guard lock(mutex_);
  return {{"mode", mode_ == Mode::kRun ? "run" : "live"},
          {"title", title_},
          {"camera", camera_ ? system::CameraJson(*camera_) : json(nullptr)},
          {"map_segment", map_segment_},
          {"has_map", map_ != nullptr},
          {"has_points", points_.has_value()},
          {"has_ground_truth", !ground_truth_.empty()},
          {"has_input_frames", frames_ != nullptr || mode_ == Mode::kLive},
          {"poses", estimate_.size()}};
}

json ViewerState::Trajectory(std::size_t since) const {
  std::lock_guard lock(mutex_);
  json estimate = json::array();
  for (std::size_t i = since; i < estimate_.size(); ++i) estimate.push_back(PoseJson(estimate_[i]));
  json keyframes = json::array();
  for (const PoseRecord& k : keyframes_) keyframes.push_back(PoseJson(k));
  json ground_truth = json::array();
  for (const PoseRecord& g : ground_truth_) ground_truth.push_back(PoseJson(g));
  return {{"total", estimate_.size()},         {"since", std::min(since, estimate_.size())},
          {"map_segment", map_segment_},       {"estimate", std::move(estimate)},
          {"keyframes", std::move(keyframes)}, {"ground_truth", std::move(ground_truth)}};
}

std::optional<std::string> ViewerState::Points() const {
  std::lock_guard lock(mutex_);
  return points_;
}

std::string ViewerState::MapDelta(std::uint32_t since) const {
  std::lock_guard lock(mutex_);
  return map_versions_.DeltaSince(since);
}

std::string ViewerState::Metrics() const {
  std::lock_guard lock(mutex_);
  return metrics_;
}

ViewerState::Rates ViewerState::RatesLocked() const {
  if (final_rates_) return *final_rates_;
  system::LiveStats base;  // a finished run: rates over the whole stream
  if (recent_stats_.size() >= 2) base = recent_stats_.front();
  const double elapsed = std::max(1e-3, stats_.elapsed_s - base.elapsed_s);
  return {(stats_.tracked - base.tracked) / elapsed,
          (stats_.iterations - base.iterations) / elapsed};
}

json ViewerState::StatsLocked() const {
  const Rates rates = RatesLocked();
  return {{"frames", stats_.frames_read},
          {"tracked", stats_.tracked},
          {"dropped", stats_.dropped},
          {"fps", rates.fps},
          {"keyframes", stats_.keyframes},
          {"gaussians", map_ != nullptr ? map_versions_.size() : stats_.gaussians},
          {"iterations", stats_.iterations},
          {"iterations_per_s", rates.iterations_per_s},
          {"shed_level", stats_.shed_level},
          {"map_version", map_versions_.version()},
          {"poses", estimate_.size()},
          {"frame_id", latest_frame_ ? latest_frame_->frame_id : -1},
          {"done", done_}};
}

json ViewerState::WaitForStats(std::uint64_t seen, std::chrono::milliseconds timeout,
                               std::uint64_t* sequence) const {
  std::unique_lock lock(mutex_);
  stats_changed_.wait_for(lock, timeout, [&] { return stats_sequence_ > seen; });
  *sequence = stats_sequence_;
  return StatsLocked();
}

std::optional<std::vector<std::uint8_t>> ViewerState::FrameRender(std::size_t k,
                                                                  const std::string& ext) const {
  std::shared_ptr<const splat::Gaussians> map;
  PoseRecord pose;
  PinholeCamera camera;
  {
    std::lock_guard lock(mutex_);
    if (map_ == nullptr || !camera_ || k >= estimate_.size()) return std::nullopt;
    if (estimate_[k].segment != map_segment_) return std::nullopt;
    map = map_;
    pose = estimate_[k];
    camera = *camera_;
  }
  return EncodeImage(RenderView(*map, camera, pose.world_from_cam), ext);
}

std::optional<std::vector<std::uint8_t>> ViewerState::FrameInput(std::size_t k,
                                                                 const std::string& ext) const {
  double timestamp = 0.0;
  {
    std::lock_guard lock(mutex_);
    if (frames_ == nullptr || k >= estimate_.size()) return std::nullopt;
    timestamp = estimate_[k].timestamp;
  }
  const std::optional<ImageRgb8> frame = frames_->FrameAt(timestamp);
  if (!frame) return std::nullopt;
  return EncodeImage(*frame, ext);
}

std::optional<std::vector<std::uint8_t>> ViewerState::LiveFrameImage(const std::string& ext) const {
  std::shared_ptr<const ImageRgb8> rgb;
  {
    std::lock_guard lock(mutex_);
    if (!latest_frame_ || latest_frame_->rgb == nullptr) return std::nullopt;
    rgb = latest_frame_->rgb;
  }
  return EncodeImage(*rgb, ext);
}

std::optional<std::vector<std::uint8_t>> ViewerState::LiveRender(const std::string& ext) const {
  std::shared_ptr<const splat::Gaussians> map;
  SE3d world_from_cam;
  PinholeCamera camera;
  {
    std::lock_guard lock(mutex_);
    if (map_ == nullptr || !camera_ || !latest_frame_) return std::nullopt;
    if (latest_frame_->segment != map_segment_) return std::nullopt;
    map = map_;
    world_from_cam = latest_frame_->world_from_cam;
    camera = *camera_;
  }
  return EncodeImage(RenderView(*map, camera, world_from_cam), ext);
}

LiveIngest::LiveIngest(ViewerState& state, system::LiveChannel& channel)
    : state_(state), channel_(channel) {
  thread_ = std::thread([this] {
    SetThisThreadsPriority("idle");
    while (!stop_.load()) {
      if (std::optional<system::LiveUpdate> update =
              channel_.queue.PopFor(std::chrono::milliseconds(100))) {
        state_.Apply(std::move(*update));
      }
    }
    while (std::optional<system::LiveUpdate> update = channel_.queue.TryPop()) {
      state_.Apply(std::move(*update));
    }
    state_.MarkDone();
  });
}

LiveIngest::~LiveIngest() { Stop(); }

void LiveIngest::Stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

}  // namespace mgso::viewer
