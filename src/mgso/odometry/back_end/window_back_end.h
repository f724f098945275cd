#pragma once
// The back end of the odometry (DSO's makeKeyFrame / makeNonKeyFrame, the half DSO calls
// "mapping"; not the 3DGS mapping::Mapper): owns the window of keyframes, their points and
// candidates and the marginalization prior. Every tracked frame comes in as a BackEndInput;
// keyframes are optimized in the window and produce a new tracking reference for the
// tracker.
//
// Owned by the window optimization thread (or, in deterministic mode, called from the
// tracking thread); communicates only through the value messages below.

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "mgso/odometry/back_end/distance_map.h"
#include "mgso/odometry/back_end/immature_point.h"
#include "mgso/odometry/back_end/keyframe_point_extension.h"
#include "mgso/odometry/back_end/point_stage.h"
#include "mgso/odometry/back_end/window.h"
#include "mgso/odometry/back_end/window_optimizer.h"
#include "mgso/odometry/front_end/coarse_tracker.h"
#include "mgso/odometry/front_end/initializer.h"
#include "mgso/odometry/front_end/pixel_selector.h"
#include "mgso/odometry/odometry_events.h"
#include "mgso/odometry/odometry_options.h"
#include "mgso/util/timer.h"

namespace mgso::odometry {

// What the initializer hands over to start a segment.
struct Initialization {
  std::shared_ptr<const PreparedFrame> first;
  InitializerResult result;  // frame_from_first of the frame carrying it, and the points
};

// Keyframe ids of a starting segment before the back end has assigned them: the
// initializer's first frame and the frame that completed the initialization.
inline constexpr int kFirstKeyframePlaceholder = -1;
inline constexpr int kSecondKeyframePlaceholder = -2;

// A tracked frame for the back end.
struct BackEndInput {
  std::shared_ptr<const PreparedFrame> frame;
  int segment = 0;
  bool is_keyframe = false;
  // The keyframe it was tracked against (kFirstKeyframePlaceholder: the segment's first,
  // for frames tracked against the initializer's provisional reference).
  int reference_keyframe = -1;
  SE3d ref_from_frame;  // its pose relative to that keyframe
  AffineBrightness brightness;
  // Set on the frame that completes the initialization: it becomes the segment's second
  // keyframe, the initializer's first frame its first.
  std::shared_ptr<const Initialization> initialization;
};

// A new tracking reference, built by the back end after a keyframe's optimization.
struct TrackingReference {
  int segment = 0;
  int keyframe_id = -1;
  int frame_id = -1;                       // the input frame the keyframe was made from
  std::unique_ptr<CoarseTracker> tracker;  // reference set
  // world_from_cam of every keyframe in the window at that moment.
  std::vector<std::pair<int, SE3d>> keyframe_poses;
};

// The new keyframe's frame id rides with the reference: with DSO's catch-up rule the back
// end may make a later frame the keyframe than the one the tracker asked for.
struct BackEndOutput {
  std::vector<OdometryEvent> events;
  std::optional<TrackingReference> reference;
  bool initialization_failed = false;  // the segment must restart
};

// What the back end may leave out when it falls behind (load shedding; the system sheds
// the 3DGS mapper first, then the densification, then the window's point budget).
struct BackEndBudget {
  // The extension's optional work: tracing extra points on non-keyframes and keyframes,
  // re-triangulating window updates (KeyframePointExtension::SetThrottled).
  bool densify = true;
  // Fraction of point_density (active points) and immature_density (new candidates) the
  // window keeps; 1 = DSO's settings.
  double point_scale = 1.0;
};

class WindowBackEnd {
 public:
  using ReferenceSink = std::function<void(TrackingReference)>;

  // `extension` (optional) adds points to the keyframes' clouds without entering the pose
  // estimation (MGSO's densification); the back end owns it through its PointStage, which
  // runs it on this thread or, after StartPointThread, on a thread of its own.
  WindowBackEnd(const OdometryOptions& options, PhotometricMode mode,
                std::unique_ptr<KeyframePointExtension> extension = nullptr);
  ~WindowBackEnd();
  WindowBackEnd(const WindowBackEnd&) = delete;
  WindowBackEnd& operator=(const WindowBackEnd&) = delete;

  // `budget`: what may be left out (the worker's choice when it falls behind; the
  // extension's points never affect the poses).
  BackEndOutput Process(const BackEndInput& input, const BackEndBudget& budget = {});
  // Threaded back end: a keyframe's tracking reference goes to `sink` as soon as its
  // window optimization is done, before point management, densification and
  // marginalization (the tracker waits for nothing else). Without a sink it comes back in
  // Process's output, after everything (the deterministic order).
  void SetReferenceSink(ReferenceSink sink) { reference_sink_ = std::move(sink); }
  // Ends the current segment: final events for the keyframes in the window, then empty.
  void EndSegment(std::vector<OdometryEvent>* events);

  // Threaded odometry: the extension runs on its own thread (point_stage.h); the events
  // that carry keyframe points go to `sink` in order once complete, instead of coming back
  // in Process's output. StopPointThread finishes what is queued (the sink gets it) and
  // returns to running it inline; it never throws (point_stage_error()).
  void StartPointThread(PointStage::Sink sink, bool realtime, const std::string& priority) {
    points_.StartThread(std::move(sink), realtime, priority);
  }
  void StopPointThread() { points_.StopThread(); }
  std::exception_ptr point_stage_error() const { return points_.error(); }
  PointStageStats point_stage_stats() const { return points_.stats(); }
  // The densification's timings (points_*); after StopPointThread when it was threaded.
  const TimingStats& point_timing() const { return points_.timing(); }

  // Keyframes of every segment with their latest (final once marginalized) poses.
  struct KeyframeRecord {
    int keyframe_id = 0;
    int frame_id = 0;
    double timestamp = 0.0;
    int segment = 0;
    SE3d world_from_cam;
    FrameBrightness brightness;  // kept current as the pose
  };
  const std::vector<KeyframeRecord>& keyframes() const { return keyframes_; }
  int active_points() const;
  int window_size() const { return static_cast<int>(window_.size()); }
  int failed_initializations() const { return failed_initializations_; }
  const TimingStats& timing() const { return timing_; }

 private:
  struct Slot {
    std::unique_ptr<Keyframe> keyframe;
    std::vector<ImmaturePoint> candidates;
  };

  void StartSegment(const BackEndInput& input, BackEndOutput* out);
  bool MakeKeyframe(const BackEndInput& input, const SE3d& cam_from_world, BackEndOutput* out);
  void TraceCandidates(const std::shared_ptr<const PreparedFrame>& frame,
                       const SE3d& cam_from_world, const AffineBrightness& brightness,
                       bool densify);
  void FlagKeyframesForMarginalization();
  void AddResidualsToNewestKeyframe();
  // DSO's activatePointsMT, in its steps.
  struct CandidateRef {
    int slot = 0;   // window_ index of the host
    int index = 0;  // in its candidates
  };
  void ActivateCandidates();
  void AdaptActivationDistance();
  void MapActivePoints(const Keyframe& newest, DistanceMap* distances) const;
  std::vector<CandidateRef> SelectForActivation(const Keyframe& newest, DistanceMap* distances,
                                                std::vector<std::vector<bool>>* remove);
  bool ActivateCandidate(const CandidateRef& candidate, bool* remove);
  void RemovePointsWithoutResiduals();
  void FlagAndRemovePoints();
  void SelectNewCandidates();
  TrackingReference MakeTrackingReference() const;
  void MarginalizeFlaggedKeyframes(std::vector<OdometryEvent>* events);
  void EmitKeyframe(const Slot& slot, std::vector<OdometryEvent>* events);
  void EmitWindowUpdate(std::vector<OdometryEvent>* events);
  // The final event of window_[slot], which then leaves the extension.
  void EmitFinal(int slot, std::vector<OdometryEvent>* events);
  // The keyframe's own points (active, then marginalized); the stage adds the extension's.
  std::vector<KeyframePoint> PointsOf(const Keyframe& keyframe) const;
  std::vector<Keyframe*> WindowKeyframes() const;
  std::vector<KeyframeView> WindowViews() const;
  // The pixels the odometry uses in window_[slot]: its candidates and its own points.
  std::vector<Vec2f> TakenPixels(const Slot& slot) const;
  int SlotIndexOf(int keyframe_id) const;
  SE3d CamFromWorldOf(int keyframe_id) const;

  OdometryOptions options_;
  PhotometricMode mode_;
  WindowOptimizer optimizer_;
  PixelSelector selector_;
  std::vector<std::unique_ptr<Slot>> window_;  // oldest first
  MarginalizationPrior prior_;
  double min_activation_distance_;
  int segment_ = -1;
  int segment_keyframes_ = 0;  // keyframes made in the current segment
  int segment_first_keyframe_ = -1;
  std::vector<KeyframeRecord> keyframes_;  // indexed by keyframe id
  int failed_initializations_ = 0;
  PointStage points_;
  ReferenceSink reference_sink_;
  BackEndBudget budget_;  // of the input being processed
  TimingStats timing_;
};

}  // namespace mgso::odometry
