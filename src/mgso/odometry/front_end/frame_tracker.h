#pragma once
// The tracking half of the odometry (DSO's trackNewCoarse and the keyframe decision):
// initializes a segment, then tracks every frame against the latest tracking reference from
// the back end, decides keyframes and hands the frames to the back end. Keeps every frame's
// pose relative to the keyframe it was tracked against.
//
// Owned by the tracking thread.

#include <memory>
#include <optional>
#include <vector>

#include "mgso/odometry/back_end/window_back_end.h"
#include "mgso/odometry/odometry_events.h"
#include "mgso/odometry/odometry_options.h"

namespace mgso::odometry {

struct TrackStep {
  FramePoseEvent pose;
  std::optional<BackEndInput> to_back_end;  // the frame for the back end, if any
  bool segment_ended = false;               // the back end must end its segment first
};

// A frame's place in the trajectory.
struct FrameRecord {
  int frame_id = 0;
  double timestamp = 0.0;
  int segment = 0;
  bool tracked = false;
  bool is_keyframe = false;
  // Until the segment's first reference arrives: kFirstKeyframePlaceholder (relative to the
  // segment's first keyframe) or kSecondKeyframePlaceholder (the second keyframe itself).
  int reference_keyframe = -1;
  SE3d ref_from_frame;
  AffineBrightness brightness;
  double exposure = 1.0;  // the frame's exposure time (1 when unknown)
  bool timed = false;     // exposure is known
};

class FrameTracker {
 public:
  FrameTracker(const OdometryOptions& options, PhotometricMode mode);

  TrackStep Track(const std::shared_ptr<const PreparedFrame>& frame);
  // A new reference from the back end (ignored if it belongs to an ended segment).
  void SetReference(TrackingReference reference);
  // The back end found the segment's initialization bad: start over at the next frame.
  void RestartSegment();

  bool has_reference() const { return tracker_ != nullptr; }
  // A keyframe asked for is still with the back end, and the last frame's keyframe flow
  // score against the old reference reached `max_flow_score` (> 0): better wait for the
  // new reference than track farther from the old one.
  bool ReferenceStale(double max_flow_score) const {
    return keyframe_pending_ && has_reference() && max_flow_score > 0 &&
           last_flow_score_ >= max_flow_score;
  }
  bool keyframe_pending() const { return keyframe_pending_; }
  // Tracking against the initializer's reference until the back end's first one arrives.
  bool provisional_reference() const {
    return has_reference() && keyframe_pending_ && reference_keyframe_ == kFirstKeyframePlaceholder;
  }
  // The next frame goes to the initializer (a segment is starting).
  bool initializing() const { return initializing_ || restart_pending_; }
  int segment() const { return segment_; }
  const std::vector<FrameRecord>& frames() const { return frames_; }
  int lost() const { return lost_; }
  int failed_initializations() const { return failed_initializations_; }
  int tracked_frames() const { return tracked_frames_; }
  const TimingStats& timing() const { return timing_; }

 private:
  TrackStep Initialize(const std::shared_ptr<const PreparedFrame>& frame);
  TrackStep TrackAgainstReference(const std::shared_ptr<const PreparedFrame>& frame);
  SE3d WorldFromKeyframe(int keyframe_id) const;
  bool HasKeyframePose(int keyframe_id) const;
  // Gives the records of the reference's segment their keyframe ids and flags.
  void ResolveKeyframeRecords(const TrackingReference& reference);
  void SetProvisionalReference(const Initialization& init);
  void StartInitializer(const std::shared_ptr<const PreparedFrame>& frame);

  OdometryOptions options_;
  PhotometricMode mode_;
  Initializer initializer_;
  std::shared_ptr<const PreparedFrame> initializer_first_;
  bool initializing_ = true;
  bool restart_pending_ = false;
  int segment_ = 0;
  std::unique_ptr<CoarseTracker> tracker_;
  int reference_keyframe_ = -1;
  std::vector<std::pair<int, SE3d>> keyframe_poses_;  // from the last reference
  double first_rmse_ = -1.0;
  LevelResiduals last_rmse_ = UnknownLevelResiduals();
  bool keyframe_pending_ = false;      // a keyframe is with the back end, no reference back yet
  double last_flow_score_ = 0.0;       // of the last tracked frame against the reference
  int requested_keyframe_frame_ = -1;  // the frame it was asked for

  std::vector<FrameRecord> frames_;
  int lost_ = 0;
  int failed_initializations_ = 0;
  int tracked_frames_ = 0;
  TimingStats timing_;
};

}  // namespace mgso::odometry
