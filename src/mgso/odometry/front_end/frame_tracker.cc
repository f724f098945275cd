#include "mgso/odometry/front_end/frame_tracker.h"

#include <algorithm>
#include <cmath>

#include "mgso/odometry/front_end/motion_hypotheses.h"
#include "mgso/util/error.h"

namespace mgso::odometry {

FrameTracker::FrameTracker(const OdometryOptions& options, PhotometricMode mode)
    : options_(options), mode_(mode), initializer_(options.initializer) {}

void FrameTracker::StartInitializer(const std::shared_ptr<const PreparedFrame>& frame) {
  initializer_.SetFirst(frame);
  initializer_first_ = frame;
}

TrackStep FrameTracker::Track(const std::shared_ptr<const PreparedFrame>& frame) {
  if (restart_pending_) {
    restart_pending_ = false;
    ++segment_;
    initializing_ = true;
    initializer_first_.reset();
    TrackStep step = Initialize(frame);
    step.segment_ended = true;
    return step;
  }
  if (initializing_) return Initialize(frame);
  return TrackAgainstReference(frame);
}

void FrameTracker::RestartSegment() {
  ++failed_initializations_;
  restart_pending_ = true;
  tracker_.reset();
}

TrackStep FrameTracker::Initialize(const std::shared_ptr<const PreparedFrame>& frame) {
  ScopedTimer timer(timing_, "initialize");
  TrackStep step;
  step.pose = FramePoseEvent{frame->id, frame->timestamp, segment_, false, false, {}, 0.0, {}};
  FrameRecord record;
  record.frame_id = frame->id;
  record.timestamp = frame->timestamp;
  record.segment = segment_;
  record.exposure = frame->exposure;
  record.timed = frame->has_exposure;
  if (initializer_first_ == nullptr) {
    StartInitializer(frame);
    frames_.push_back(record);
    return step;
  }
  const InitializerStatus status = initializer_.TrackFrame(*frame);
  if (status == InitializerStatus::kFailed) {
    ++failed_initializations_;
    StartInitializer(frame);  // start over from this frame
    frames_.push_back(record);
    return step;
  }
  if (status != InitializerStatus::kReady) {
    frames_.push_back(record);
    return step;
  }
  // Initialized: the first frame and this one become the segment's first two keyframes.
  auto init = std::make_shared<Initialization>();
  init->first = initializer_first_;
  init->result = initializer_.Result();
  for (FrameRecord& r : frames_) {
    if (r.segment == segment_ && r.frame_id == initializer_first_->id) {
      r.tracked = true;
      r.is_keyframe = true;
      r.reference_keyframe = kFirstKeyframePlaceholder;  // resolved when its id is known
      r.ref_from_frame = SE3d();
    }
  }
  record.tracked = true;
  record.is_keyframe = true;
  record.reference_keyframe = kSecondKeyframePlaceholder;  // the second keyframe: itself
  frames_.push_back(record);
  initializing_ = false;
  tracker_.reset();
  keyframe_pending_ = true;
  requested_keyframe_frame_ = frame->id;
  step.pose.tracked = true;
  step.pose.is_keyframe = true;
  step.pose.world_from_cam = init->result.frame_from_first.Inverse();
  BackEndInput input;
  input.frame = frame;
  input.segment = segment_;
  input.is_keyframe = true;
  input.initialization = init;
  step.to_back_end = std::move(input);
  SetProvisionalReference(*init);
  return step;
}

void FrameTracker::SetProvisionalReference(const Initialization& init) {
  // DSO's initializeFromInitializer sets the tracking reference in the tracking thread: the
  // first frame with the initializer's depths. Until the back end's first reference (both
  // keyframes optimized in the window) replaces it, frames track against it; their records
  // hold the placeholder ids resolved in SetReference.
  std::vector<ReferencePoint> points;
  points.reserve(init.result.points.size());
  for (const InitialPoint& p : init.result.points) points.push_back({p.u, p.v, p.idepth, 1.0f});
  tracker_ = std::make_unique<CoarseTracker>(options_.tracker, mode_);
  tracker_->SetReference(init.first, AffineBrightness{}, points);
  reference_keyframe_ = kFirstKeyframePlaceholder;
  keyframe_poses_ = {{kFirstKeyframePlaceholder, SE3d()},
                     {kSecondKeyframePlaceholder, init.result.frame_from_first.Inverse()}};
  first_rmse_ = -1.0;
  last_rmse_ = UnknownLevelResiduals();
  last_flow_score_ = 0.0;
}

void FrameTracker::SetReference(TrackingReference reference) {
  if (reference.tracker == nullptr) return;
  // The records are fixed up even when the segment has ended meanwhile (the track was lost
  // while the back end still worked on it): its keyframes stay in the back end's list.
  ResolveKeyframeRecords(reference);
  if (reference.segment != segment_ || restart_pending_) return;
  tracker_ = std::move(reference.tracker);
  reference_keyframe_ = reference.keyframe_id;
  keyframe_poses_ = std::move(reference.keyframe_poses);
  first_rmse_ = -1.0;
  last_flow_score_ = 0.0;
  keyframe_pending_ = false;
  requested_keyframe_frame_ = -1;
}

void FrameTracker::ResolveKeyframeRecords(const TrackingReference& reference) {
  const bool current = reference.segment == segment_ && !restart_pending_;
  // The frames waiting for a keyframe id (the segment's first two keyframes) get theirs.
  for (FrameRecord& r : frames_) {
    if (r.segment != reference.segment || r.reference_keyframe >= 0) continue;
    const int first = reference.keyframe_poses.front().first;
    r.reference_keyframe =
        r.reference_keyframe == kFirstKeyframePlaceholder ? first : reference.keyframe_id;
  }
  // The frame the back end made this keyframe is the keyframe itself from now on; the one
  // the tracker asked for, when the back end made a newer one instead (DSO's catch-up
  // rule: only the newest frame becomes a keyframe), stays a tracked frame.
  const int requested = current ? requested_keyframe_frame_ : reference.frame_id;
  for (auto it = frames_.rbegin(); it != frames_.rend(); ++it) {
    if (it->segment > reference.segment) continue;
    if (it->segment < reference.segment) break;
    if (it->frame_id == reference.frame_id) {
      it->is_keyframe = true;
      it->reference_keyframe = reference.keyframe_id;
      it->ref_from_frame = SE3d();
    } else if (it->frame_id == requested) {
      it->is_keyframe = false;
    }
    if (it->frame_id <= std::min(reference.frame_id, requested)) break;
  }
}

bool FrameTracker::HasKeyframePose(int keyframe_id) const {
  for (const auto& entry : keyframe_poses_) {
    if (entry.first == keyframe_id) return true;
  }
  return false;
}

SE3d FrameTracker::WorldFromKeyframe(int keyframe_id) const {
  for (const auto& [id, pose] : keyframe_poses_) {
    if (id == keyframe_id) return pose;
  }
  return SE3d();
}

TrackStep FrameTracker::TrackAgainstReference(const std::shared_ptr<const PreparedFrame>& frame) {
  MGSO_CHECK(tracker_ != nullptr, "tracking without a reference");
  Stopwatch watch;
  TrackStep step;
  const SE3d world_from_ref = WorldFromKeyframe(reference_keyframe_);
  // The last two tracked frames of this segment, for the motion hypotheses.
  std::optional<SE3d> world_from_last;
  std::optional<SE3d> world_from_prelast;
  AffineBrightness brightness_guess = tracker_->reference_brightness();
  int found = 0;
  for (auto it = frames_.rbegin(); it != frames_.rend() && found < 2; ++it) {
    if (it->segment != segment_ || !it->tracked || !HasKeyframePose(it->reference_keyframe)) break;
    const SE3d world_from_frame = WorldFromKeyframe(it->reference_keyframe) * it->ref_from_frame;
    if (found == 0) {
      world_from_last = world_from_frame;
      brightness_guess = it->brightness;
    } else {
      world_from_prelast = world_from_frame;
    }
    ++found;
  }
  const std::vector<SE3d> hypotheses =
      MakeMotionHypotheses(world_from_ref, world_from_last, world_from_prelast);
  const FrameTrackResult result =
      TrackWithHypotheses(*tracker_, *frame, hypotheses, brightness_guess, last_rmse_);
  timing_.Add("track", watch.ElapsedMs());

  if (result.lost) {
    // The frame starts the next segment's initializer.
    ++lost_;
    ++segment_;
    initializing_ = true;
    tracker_.reset();
    initializer_first_.reset();
    step = Initialize(frame);
    step.segment_ended = true;
    return step;
  }
  ++tracked_frames_;
  last_rmse_ = result.achieved_rmse;
  if (first_rmse_ < 0) first_rmse_ = result.achieved_rmse[0];

  const SE3d& frame_from_ref = result.best.frame_from_ref;
  const PreparedFrame& reference = tracker_->reference();
  const double relative_a =
      RelativeBrightness(reference.exposure, frame->exposure, tracker_->reference_brightness(),
                         result.best.brightness)[0];
  const KeyframeDecision decision =
      DecideKeyframe(options_.keyframe, result.best.flow, relative_a, result.best.rmse[0],
                     first_rmse_, frame->pyramid.width(), frame->pyramid.height());
  // One keyframe at a time: while the back end works on one, frames track against the old
  // reference and are not made keyframes.
  const bool is_keyframe = decision.needed && !keyframe_pending_;
  last_flow_score_ = decision.flow_score;
  if (is_keyframe) {
    keyframe_pending_ = true;
    requested_keyframe_frame_ = frame->id;
  }

  FrameRecord record;
  record.frame_id = frame->id;
  record.timestamp = frame->timestamp;
  record.segment = segment_;
  record.tracked = true;
  record.is_keyframe = is_keyframe;
  record.reference_keyframe = reference_keyframe_;
  record.ref_from_frame = frame_from_ref.Inverse();
  record.brightness = result.best.brightness;
  record.exposure = frame->exposure;
  record.timed = frame->has_exposure;
  frames_.push_back(record);

  step.pose = FramePoseEvent{frame->id,
                             frame->timestamp,
                             segment_,
                             true,
                             is_keyframe,
                             world_from_ref * record.ref_from_frame,
                             result.best.rmse[0],
                             {true, frame->has_exposure, frame->exposure, result.best.brightness.a,
                              result.best.brightness.b}};
  BackEndInput input;
  input.frame = frame;
  input.segment = segment_;
  input.is_keyframe = is_keyframe;
  input.reference_keyframe = reference_keyframe_;
  input.ref_from_frame = record.ref_from_frame;
  input.brightness = result.best.brightness;
  step.to_back_end = std::move(input);
  return step;
}

}  // namespace mgso::odometry
