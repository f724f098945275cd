#include "mgso/odometry/back_end/window_back_end.h"

#include <algorithm>
#include <cmath>

#include "mgso/odometry/back_end/distance_map.h"
#include "mgso/util/error.h"

namespace mgso::odometry {
namespace {

const OdometryOptions& Validated(const OdometryOptions& options) {
  options.Validate();
  return options;
}

// A density under load shedding (at least DSO's lower bound of 100, odometry_options.cc).
int ScaledDensity(int density, double scale) {
  if (scale >= 1.0) return density;
  return std::max(100, static_cast<int>(std::lround(density * scale)));
}

// What the mapper needs of a keyframe's photometric state (its exposure and current a, b).
FrameBrightness BrightnessOf(const Keyframe& keyframe) {
  const AffineBrightness ab = keyframe.brightness();
  return {true, keyframe.frame->has_exposure, keyframe.exposure(), ab.a, ab.b};
}

}  // namespace

WindowBackEnd::WindowBackEnd(const OdometryOptions& options, PhotometricMode mode,
                             std::unique_ptr<KeyframePointExtension> extension)
    : options_(Validated(options)),
      mode_(mode),
      optimizer_(options.window, mode),
      selector_(options.selection),
      min_activation_distance_(options.initial_activation_distance),
      points_(std::move(extension)) {}

WindowBackEnd::~WindowBackEnd() = default;

std::vector<Keyframe*> WindowBackEnd::WindowKeyframes() const {
  std::vector<Keyframe*> window;
  window.reserve(window_.size());
  for (const auto& slot : window_) window.push_back(slot->keyframe.get());
  return window;
}

std::vector<KeyframeView> WindowBackEnd::WindowViews() const {
  std::vector<KeyframeView> views;
  views.reserve(window_.size());
  for (const auto& slot : window_) views.push_back(ViewOf(*slot->keyframe));
  return views;
}

std::vector<Vec2f> WindowBackEnd::TakenPixels(const Slot& slot) const {
  std::vector<Vec2f> taken;
  taken.reserve(slot.candidates.size() + slot.keyframe->points.size());
  for (const ImmaturePoint& p : slot.candidates) taken.emplace_back(p.u(), p.v());
  for (const ActivePoint& p : slot.keyframe->points) taken.emplace_back(p.u, p.v);
  return taken;
}

int WindowBackEnd::SlotIndexOf(int keyframe_id) const {
  for (int i = 0; i < static_cast<int>(window_.size()); ++i) {
    if (window_[i]->keyframe->id == keyframe_id) return i;
  }
  return -1;
}

SE3d WindowBackEnd::CamFromWorldOf(int keyframe_id) const {
  const int slot = SlotIndexOf(keyframe_id);
  if (slot >= 0) return window_[slot]->keyframe->cam_from_world();
  return keyframes_.at(keyframe_id).world_from_cam.Inverse();
}

int WindowBackEnd::active_points() const {
  int n = 0;
  for (const auto& slot : window_) n += static_cast<int>(slot->keyframe->points.size());
  return n;
}

BackEndOutput WindowBackEnd::Process(const BackEndInput& input, const BackEndBudget& budget) {
  BackEndOutput out;
  budget_ = budget;
  points_.BeginStep();
  if (input.initialization != nullptr) {
    StartSegment(input, &out);
    return out;
  }
  if (input.segment != segment_ || window_.empty()) return out;  // its segment has ended
  // The tracked pose relative to its reference keyframe, applied to that keyframe's
  // current estimate (DSO: camToWorld = trackingRef->camToWorld · camToTrackingRef).
  // Frames tracked against the initializer's provisional reference hold a placeholder for
  // the segment's first keyframe (FrameTracker::SetProvisionalReference).
  const int reference = input.reference_keyframe == kFirstKeyframePlaceholder
                            ? segment_first_keyframe_
                            : input.reference_keyframe;
  const SE3d cam_from_world = input.ref_from_frame.Inverse() * CamFromWorldOf(reference);
  if (input.is_keyframe) {
    ScopedTimer timer(timing_, "keyframe");
    MakeKeyframe(input, cam_from_world, &out);
  } else {
    ScopedTimer timer(timing_, "non_keyframe");
    TraceCandidates(input.frame, cam_from_world, input.brightness, budget.densify);
  }
  return out;
}

void WindowBackEnd::StartSegment(const BackEndInput& input, BackEndOutput* out) {
  EndSegment(&out->events);
  segment_ = input.segment;
  segment_keyframes_ = 0;
  min_activation_distance_ = options_.initial_activation_distance;
  const Initialization& init = *input.initialization;
  const std::shared_ptr<const PreparedFrame>& first = init.first;

  // The initializer's first frame becomes the segment's first keyframe and world origin.
  auto slot = std::make_unique<Slot>();
  slot->keyframe = std::make_unique<Keyframe>();
  Keyframe& kf = *slot->keyframe;
  kf.id = static_cast<int>(keyframes_.size());
  kf.frame_id = first->id;
  kf.frame = first;
  kf.gauge_prior = true;
  for (const InitialPoint& p : init.result.points) {
    ActivePoint point;
    if (!MakeActivePoint(first->pyramid, p.u, p.v, p.idepth, p.type, &point)) continue;
    point.depth_prior = options_.window.depth_prior;
    kf.points.push_back(std::move(point));
  }
  keyframes_.push_back({kf.id, first->id, first->timestamp, segment_, SE3d(), BrightnessOf(kf)});
  segment_first_keyframe_ = kf.id;
  ++segment_keyframes_;
  window_.push_back(std::move(slot));
  prior_ = MarginalizationPrior();
  prior_.AddFrame();
  if (points_.has_extension()) {
    points_.Submit(PointKeyframeCommand{WindowViews(), TakenPixels(*window_.front())},
                   &out->events);
  }
  EmitKeyframe(*window_.front(), &out->events);
  // The frame that completed the initialization, at the initializer's pose.
  MakeKeyframe(input, init.result.frame_from_first, out);
}

void WindowBackEnd::EndSegment(std::vector<OdometryEvent>* events) {
  points_.BeginStep();
  for (int s = 0; s < static_cast<int>(window_.size()); ++s) EmitFinal(s, events);
  window_.clear();
  prior_ = MarginalizationPrior();
}

bool WindowBackEnd::MakeKeyframe(const BackEndInput& input, const SE3d& cam_from_world,
                                 BackEndOutput* out) {
  const std::shared_ptr<const PreparedFrame>& frame = input.frame;
  TraceCandidates(frame, cam_from_world, input.brightness, budget_.densify);
  FlagKeyframesForMarginalization();

  auto slot = std::make_unique<Slot>();
  slot->keyframe = std::make_unique<Keyframe>();
  Keyframe& kf = *slot->keyframe;
  kf.id = static_cast<int>(keyframes_.size());
  kf.frame_id = frame->id;
  kf.frame = frame;
  kf.cam_from_world_fej = cam_from_world;  // the tracked pose is the first estimate
  kf.brightness_fej = input.brightness;
  kf.energy_threshold = window_.back()->keyframe->energy_threshold;
  window_.push_back(std::move(slot));
  prior_.AddFrame();
  keyframes_.push_back(
      {kf.id, frame->id, frame->timestamp, segment_, cam_from_world.Inverse(), BrightnessOf(kf)});
  ++segment_keyframes_;

  AddResidualsToNewestKeyframe();
  ActivateCandidates();

  std::vector<Keyframe*> window = WindowKeyframes();
  WindowOptimizationResult result;
  {
    ScopedTimer timer(timing_, "window_optimization");
    result = optimizer_.Optimize(window, prior_);
  }
  // DSO's check that the initialization was good: a high window RMSE at the 2nd–4th
  // keyframe of a segment means the initial depths were wrong.
  const int count = segment_keyframes_;
  if (!result.finite ||
      (count >= 2 && count <= 4 && result.rmse > options_.initialization_failure_rmse[count - 2])) {
    ++failed_initializations_;
    out->initialization_failed = true;
    EndSegment(&out->events);
    return false;
  }

  RemovePointsWithoutResiduals();
  if (reference_sink_) {
    reference_sink_(MakeTrackingReference());
  } else {
    out->reference = MakeTrackingReference();
  }
  FlagAndRemovePoints();
  SelectNewCandidates();
  if (points_.has_extension()) {
    points_.Submit(PointKeyframeCommand{WindowViews(), TakenPixels(*window_.back())}, &out->events);
  }
  for (const auto& s : window_) {
    keyframes_[s->keyframe->id].world_from_cam = s->keyframe->world_from_cam();
    keyframes_[s->keyframe->id].brightness = BrightnessOf(*s->keyframe);
  }
  EmitKeyframe(*window_.back(), &out->events);
  EmitWindowUpdate(&out->events);
  MarginalizeFlaggedKeyframes(&out->events);
  return true;
}

TrackingReference WindowBackEnd::MakeTrackingReference() const {
  const Keyframe& newest = *window_.back()->keyframe;
  std::vector<ReferencePoint> points;
  for (const auto& slot : window_) {
    for (const ActivePoint& p : slot->keyframe->points) {
      if (p.last_targets[0] != newest.id || p.last_states[0] != ResidualState::kIn) continue;
      for (const PointResidual& r : p.residuals) {
        if (r.target != newest.id) continue;
        // DSO's weight sqrt(1e-3 / H⁻¹): well-constrained points dominate the depth map.
        points.push_back({r.projected_u, r.projected_v, r.projected_idepth,
                          std::sqrt(1e-3f * std::max(p.idepth_hessian, 1e-9f))});
      }
    }
  }
  TrackingReference reference;
  reference.segment = segment_;
  reference.keyframe_id = newest.id;
  reference.frame_id = newest.frame_id;
  reference.tracker = std::make_unique<CoarseTracker>(options_.tracker, mode_);
  reference.tracker->SetReference(newest.frame, newest.brightness(), points);
  for (const auto& slot : window_) {
    reference.keyframe_poses.emplace_back(slot->keyframe->id, slot->keyframe->world_from_cam());
  }
  return reference;
}

void WindowBackEnd::TraceCandidates(const std::shared_ptr<const PreparedFrame>& frame_ptr,
                                    const SE3d& cam_from_world, const AffineBrightness& brightness,
                                    bool densify) {
  const PreparedFrame& frame = *frame_ptr;
  {
    ScopedTimer timer(timing_, "trace");
    const PinholeCamera& camera = frame.pyramid.cameras[0];
    for (const auto& slot : window_) {
      const Keyframe& host = *slot->keyframe;
      const SE3d target_from_host = cam_from_world * host.world_from_cam();
      const Vec2d relative =
          RelativeBrightness(host.exposure(), frame.exposure, host.brightness(), brightness);
      const HostToTarget pair = HostToTarget::Make(target_from_host, camera, relative);
      for (ImmaturePoint& point : slot->candidates)
        point.TraceOn(frame.pyramid, pair, options_.trace);
    }
  }
  if (points_.has_extension() && densify) {
    points_.Submit(PointFrameCommand{WindowViews(), frame_ptr, cam_from_world, brightness},
                   nullptr);
  }
}

void WindowBackEnd::SelectNewCandidates() {
  Slot& newest = *window_.back();
  const FramePyramid& pyramid = newest.keyframe->frame->pyramid;
  newest.candidates.clear();
  const int density = ScaledDensity(options_.immature_density, budget_.point_scale);
  for (const SelectedPixel& pixel : selector_.Select(pyramid, density)) {
    ImmaturePoint point(pyramid, pixel);
    if (point.valid()) newest.candidates.push_back(point);
  }
}

void WindowBackEnd::AdaptActivationDistance() {
  // DSO's ladder: the further the active point count is from the target, the larger the
  // change of the minimum distance between active points (in pixels, kept in [0, 4]).
  const double n = active_points();
  const double want = ScaledDensity(options_.point_density, budget_.point_scale);
  if (n < want * 0.66) min_activation_distance_ -= 0.8;
  if (n < want * 0.8) {
    min_activation_distance_ -= 0.5;
  } else if (n < want * 0.9) {
    min_activation_distance_ -= 0.2;
  } else if (n < want) {
    min_activation_distance_ -= 0.1;
  }
  if (n > want * 1.5) min_activation_distance_ += 0.8;
  if (n > want * 1.3) min_activation_distance_ += 0.5;
  if (n > want * 1.15) min_activation_distance_ += 0.2;
  if (n > want) min_activation_distance_ += 0.1;
  min_activation_distance_ = std::clamp(min_activation_distance_, 0.0, 4.0);
}

void WindowBackEnd::MapActivePoints(const Keyframe& newest, DistanceMap* distances) const {
  const PinholeCamera& camera = newest.frame->pyramid.cameras[0];
  const SE3d newest_from_world = newest.cam_from_world();
  distances->Reset(camera.width, camera.height);
  std::vector<Eigen::Vector2f> projected;
  for (const auto& slot : window_) {
    const Keyframe& host = *slot->keyframe;
    if (&host == &newest) continue;
    const SE3d newest_from_host = newest_from_world * host.world_from_cam();
    for (const ActivePoint& p : host.points) {
      const Vec3d x = newest_from_host * (camera.Unproject(Vec2d(p.u, p.v)) / p.idepth);
      if (x.z() <= 0) continue;
      projected.push_back(camera.Project(x).cast<float>());
    }
  }
  distances->AddPoints(projected);
  distances->Compute();
}

std::vector<WindowBackEnd::CandidateRef> WindowBackEnd::SelectForActivation(
    const Keyframe& newest, DistanceMap* distances, std::vector<std::vector<bool>>* remove) {
  // Candidates that can no longer become points are marked for removal: unbounded or
  // outliers, not ready while their host leaves the window or after they left the image,
  // behind or outside the newest keyframe. Of the ready ones, those far enough from every
  // active point (and from those selected before them) are selected.
  const PinholeCamera& camera = newest.frame->pyramid.cameras[0];
  const SE3d newest_from_world = newest.cam_from_world();
  std::vector<CandidateRef> selected;
  for (int s = 0; s < static_cast<int>(window_.size()); ++s) {
    Slot& slot = *window_[s];
    (*remove)[s].assign(slot.candidates.size(), false);
    const Keyframe& host = *slot.keyframe;
    if (&host == &newest) continue;
    const SE3d newest_from_host = newest_from_world * host.world_from_cam();
    for (int i = 0; i < static_cast<int>(slot.candidates.size()); ++i) {
      const ImmaturePoint& point = slot.candidates[i];
      if (!point.bounded() || point.last_status() == TraceStatus::kOutlier) {
        (*remove)[s][i] = true;
        continue;
      }
      if (!CanActivate(point)) {
        if (host.flagged_for_marginalization || point.last_status() == TraceStatus::kOob) {
          (*remove)[s][i] = true;
        }
        continue;
      }
      const float idepth = 0.5f * (point.idepth_min() + point.idepth_max());
      const Vec3d x = newest_from_host * (camera.Unproject(Vec2d(point.u(), point.v())) / idepth);
      const Vec2d uv = camera.Project(x);
      if (!(x.z() > 0) || !camera.InImage(uv, 1.0)) {
        (*remove)[s][i] = true;
        continue;
      }
      const float distance = static_cast<float>(
          distances->Distance(static_cast<float>(uv.x()), static_cast<float>(uv.y())));
      if (FarEnoughToActivate(distance, static_cast<float>(min_activation_distance_),
                              point.type())) {
        distances->AddPointAndUpdate(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
        selected.push_back({s, i});
      }
    }
  }
  return selected;
}

bool WindowBackEnd::ActivateCandidate(const CandidateRef& c, bool* remove) {
  // Depth-only optimization against the window, then activation with a residual in every
  // keyframe where the point is an inlier. Returns whether it became a point; *remove says
  // whether the candidate is done (activated, or beyond hope).
  Slot& slot = *window_[c.slot];
  const Keyframe& host = *slot.keyframe;
  const PinholeCamera& camera = window_.back()->keyframe->frame->pyramid.cameras[0];
  std::vector<ActivationTarget> targets;
  std::vector<int> target_ids;
  for (const auto& other : window_) {
    const Keyframe& target = *other->keyframe;
    if (&target == &host) continue;
    ActivationTarget t;
    t.frame = &target.frame->pyramid;
    t.host_to_target =
        HostToTarget::Make(target.cam_from_world() * host.world_from_cam(), camera,
                           RelativeBrightness(host.exposure(), target.exposure(), host.brightness(),
                                              target.brightness()));
    targets.push_back(t);
    target_ids.push_back(target.id);
  }
  ImmaturePoint& candidate = slot.candidates[c.index];
  ActivationFailure failure;
  const auto result = OptimizeImmaturePoint(candidate, targets, options_.activation, &failure);
  if (!result) {
    *remove = failure == ActivationFailure::kNoInliers;
    return false;
  }
  *remove = true;
  if (result->num_inliers < options_.min_good_active_residuals || !std::isfinite(result->idepth) ||
      !(result->idepth > 0)) {
    return false;
  }
  ActivePoint point;
  if (!MakeActivePoint(host.frame->pyramid, candidate.u(), candidate.v(), result->idepth,
                       candidate.type(), &point)) {
    return false;
  }
  for (std::size_t t = 0; t < targets.size(); ++t) {
    if (result->states[t] == ImmatureResidualState::kInlier) {
      point.residuals.push_back({target_ids[t]});
    }
  }
  slot.keyframe->points.push_back(std::move(point));
  return true;
}

void WindowBackEnd::ActivateCandidates() {
  ScopedTimer timer(timing_, "activation");
  AdaptActivationDistance();
  const Keyframe& newest = *window_.back()->keyframe;
  DistanceMap distances;  // where the active points already are, in the newest keyframe
  MapActivePoints(newest, &distances);
  std::vector<std::vector<bool>> remove(window_.size());
  for (const CandidateRef& c : SelectForActivation(newest, &distances, &remove)) {
    bool done = false;
    ActivateCandidate(c, &done);
    if (done) remove[c.slot][c.index] = true;
  }
  for (int s = 0; s < static_cast<int>(window_.size()); ++s) {
    auto& candidates = window_[s]->candidates;
    std::vector<ImmaturePoint> kept;
    kept.reserve(candidates.size());
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (!remove[s][i]) kept.push_back(candidates[i]);
    }
    candidates = std::move(kept);
  }
}

void WindowBackEnd::AddResidualsToNewestKeyframe() {
  const int newest = window_.back()->keyframe->id;
  for (std::size_t s = 0; s + 1 < window_.size(); ++s) {
    for (ActivePoint& point : window_[s]->keyframe->points) {
      point.residuals.push_back({newest});
    }
  }
}

void WindowBackEnd::RemovePointsWithoutResiduals() {
  for (const auto& slot : window_) {
    Keyframe& kf = *slot->keyframe;
    const std::size_t before = kf.points.size();
    std::erase_if(kf.points, [](const ActivePoint& p) { return p.residuals.empty(); });
    kf.num_dropped_points += static_cast<int>(before - kf.points.size());
  }
}

void WindowBackEnd::FlagAndRemovePoints() {
  ScopedTimer timer(timing_, "point_removal");
  std::vector<int> flagged_ids;
  for (const auto& slot : window_) {
    if (slot->keyframe->flagged_for_marginalization) flagged_ids.push_back(slot->keyframe->id);
  }
  auto is_flagged = [&](int id) {
    return std::find(flagged_ids.begin(), flagged_ids.end(), id) != flagged_ids.end();
  };
  const int min_res = options_.min_good_active_residuals;
  std::vector<std::pair<int, int>> to_marginalize;
  std::vector<std::vector<bool>> remove(window_.size());
  for (int s = 0; s < static_cast<int>(window_.size()); ++s) {
    Keyframe& host = *window_[s]->keyframe;
    remove[s].assign(host.points.size(), false);
    for (int i = 0; i < static_cast<int>(host.points.size()); ++i) {
      const ActivePoint& point = host.points[i];
      const int total = static_cast<int>(point.residuals.size());
      if (!(point.idepth > 0) || total == 0) {
        remove[s][i] = true;
        continue;
      }
      // DSO's isOOB: seen in too few keyframes that stay, or lost in the newest ones.
      int in_flagged = 0;
      for (const PointResidual& r : point.residuals) {
        if (r.state == ResidualState::kIn && is_flagged(r.target)) ++in_flagged;
      }
      const int good = point.NumResidualsIn();
      bool out = host.flagged_for_marginalization;
      if (total >= min_res && good > options_.min_good_residuals_for_marginalization + 10 &&
          total - in_flagged < min_res) {
        out = true;
      }
      if (point.last_targets[0] >= 0 && point.last_states[0] == ResidualState::kOob) out = true;
      if (total >= 2 && point.last_targets[0] >= 0 && point.last_targets[1] >= 0 &&
          point.last_states[0] == ResidualState::kOutlier &&
          point.last_states[1] == ResidualState::kOutlier) {
        out = true;
      }
      if (!out) continue;
      remove[s][i] = true;
      if (total >= min_res &&
          good >= std::min(options_.min_good_residuals_for_marginalization,
                           static_cast<int>(window_.size()) - 1) &&
          double{point.idepth_hessian} > options_.min_idepth_hessian_for_marginalization) {
        to_marginalize.emplace_back(s, i);
      }
    }
  }
  if (!to_marginalize.empty()) {
    optimizer_.MarginalizePoints(WindowKeyframes(), to_marginalize, prior_);
  }
  std::vector<int> marginalized_per_slot(window_.size(), 0);
  for (const auto& [s, i] : to_marginalize) {
    ++marginalized_per_slot[s];
    ActivePoint kept = window_[s]->keyframe->points[i];
    kept.residuals.clear();
    window_[s]->keyframe->marginalized_points.push_back(std::move(kept));
  }
  for (int s = 0; s < static_cast<int>(window_.size()); ++s) {
    Keyframe& host = *window_[s]->keyframe;
    std::vector<ActivePoint> kept;
    kept.reserve(host.points.size());
    int removed = 0;
    for (std::size_t i = 0; i < host.points.size(); ++i) {
      if (remove[s][i]) {
        ++removed;
      } else {
        kept.push_back(std::move(host.points[i]));
      }
    }
    host.points = std::move(kept);
    host.num_marginalized_points += marginalized_per_slot[s];
    host.num_dropped_points += removed - marginalized_per_slot[s];
  }
}

void WindowBackEnd::FlagKeyframesForMarginalization() {
  const Keyframe& newest = *window_.back()->keyframe;
  const int n = static_cast<int>(window_.size());
  int flagged = 0;
  for (const auto& slot : window_) {
    Keyframe& kf = *slot->keyframe;
    const int in = static_cast<int>(kf.points.size() + slot->candidates.size());
    const int out = kf.num_marginalized_points + kf.num_dropped_points;
    const double relative_a = RelativeBrightness(newest.exposure(), kf.exposure(),
                                                 newest.brightness(), kf.brightness())[0];
    if ((in < options_.min_points_remaining * (in + out) ||
         std::abs(std::log(relative_a)) > options_.max_log_affine_in_window) &&
        n - flagged > options_.min_frames) {
      kf.flagged_for_marginalization = true;
      ++flagged;
    }
  }
  if (n - flagged < options_.max_frames) return;
  // DSO's distance score: keep keyframes spread out, close to the newest one.
  double best_score = 1.0;
  Keyframe* best = nullptr;
  for (const auto& slot : window_) {
    Keyframe& kf = *slot->keyframe;
    if (&kf == &newest || kf.gauge_prior || kf.flagged_for_marginalization) continue;
    const SE3d world_from_kf = kf.world_from_cam();
    double score = 0.0;
    for (const auto& other : window_) {
      const Keyframe& o = *other->keyframe;
      if (&o == &kf) continue;
      const double d = (o.cam_from_world() * world_from_kf).translation().norm();
      score += 1.0 / (1e-5 + d);
    }
    score *= -std::sqrt((newest.cam_from_world() * world_from_kf).translation().norm());
    if (score < best_score) {
      best_score = score;
      best = &kf;
    }
  }
  if (best != nullptr) best->flagged_for_marginalization = true;
}

void WindowBackEnd::MarginalizeFlaggedKeyframes(std::vector<OdometryEvent>* events) {
  for (int s = 0; s < static_cast<int>(window_.size());) {
    Keyframe& kf = *window_[s]->keyframe;
    if (!kf.flagged_for_marginalization) {
      ++s;
      continue;
    }
    ScopedTimer timer(timing_, "keyframe_marginalization");
    // Its points were marginalized or dropped in FlagAndRemovePoints.
    std::vector<Keyframe*> window = WindowKeyframes();
    optimizer_.MarginalizeFrame(window, s, prior_);
    // Observations of other points in it are dropped (DSO).
    for (const auto& other : window_) {
      for (ActivePoint& p : other->keyframe->points) {
        std::erase_if(p.residuals, [&](const PointResidual& r) { return r.target == kf.id; });
      }
    }
    EmitFinal(s, events);
    window_.erase(window_.begin() + s);
  }
}

void WindowBackEnd::EmitFinal(int slot, std::vector<OdometryEvent>* events) {
  const Keyframe& kf = *window_[slot]->keyframe;
  keyframes_[kf.id].world_from_cam = kf.world_from_cam();
  keyframes_[kf.id].brightness = BrightnessOf(kf);
  points_.Submit(PointFinalCommand{WindowViews(), slot,
                                   KeyframeFinalEvent{kf.id, segment_, kf.world_from_cam(),
                                                      PointsOf(kf), kf.frame_id, BrightnessOf(kf)}},
                 events);
}

std::vector<KeyframePoint> WindowBackEnd::PointsOf(const Keyframe& keyframe) const {
  std::vector<KeyframePoint> points;
  points.reserve(keyframe.points.size() + keyframe.marginalized_points.size());
  auto add = [&](const ActivePoint& p, KeyframePoint::Source source) {
    KeyframePoint out;
    out.u = p.u;
    out.v = p.v;
    out.idepth = p.idepth;
    out.idepth_hessian = p.idepth_hessian;
    out.confidence = p.idepth_hessian;
    out.rgb = PointColour(keyframe.frame->rgb, p.u, p.v);
    out.source = source;
    points.push_back(out);
  };
  for (const ActivePoint& p : keyframe.points) add(p, KeyframePoint::Source::kActive);
  for (const ActivePoint& p : keyframe.marginalized_points) {
    add(p, KeyframePoint::Source::kMarginalized);
  }
  return points;
}

void WindowBackEnd::EmitKeyframe(const Slot& slot, std::vector<OdometryEvent>* events) {
  const Keyframe& kf = *slot.keyframe;
  KeyframeEvent event;
  event.keyframe_id = kf.id;
  event.frame_id = kf.frame_id;
  event.timestamp = kf.frame->timestamp;
  event.segment = segment_;
  event.world_from_cam = kf.world_from_cam();
  event.rgb = std::shared_ptr<const ImageRgb8>(kf.frame, &kf.frame->rgb);
  event.points = PointsOf(kf);
  event.brightness = BrightnessOf(kf);
  points_.Submit(PointEventCommand{std::move(event), {ViewOf(kf)}, !budget_.densify}, events);
}

void WindowBackEnd::EmitWindowUpdate(std::vector<OdometryEvent>* events) {
  WindowUpdateEvent event;
  event.segment = segment_;
  for (const auto& slot : window_) {
    const Keyframe& kf = *slot->keyframe;
    event.keyframes.push_back({kf.id, kf.world_from_cam(), PointsOf(kf), BrightnessOf(kf)});
  }
  points_.Submit(PointEventCommand{std::move(event), WindowViews(), !budget_.densify}, events);
}

}  // namespace mgso::odometry
