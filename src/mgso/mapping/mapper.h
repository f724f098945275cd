#pragma once
// The online Gaussian mapper (MGSO's dense reconstruction): consumes the odometry's events,
// keeps the keyframes (pose, image, Gaussian pyramid, use counts), seeds Gaussians from
// their points where the map is still empty, and trains the 3DGS map one iteration at a
// time on keyframes drawn by Photo-SLAM's times-of-use scheme, each at its current
// Gaussian-pyramid level (L1 + SSIM, Adam, AbsGS densification and opacity pruning on the
// trainer's schedule). docs/mapping.md describes the rules and their costs.
//
// Segments: the odometry starts a new world with its own scale when tracking is lost
// (SegmentStartEvent). Every segment has its own keyframes, map and trainer; the output
// map is the segment with the most keyframes (ties: the earlier one).
//
// Threads: single-threaded, not thread-safe. The class is owned by the mapping thread,
// which calls Handle() for each event it dequeues and TrainStep() in between; the data-
// parallel stages inside (projection, rasterizer, loss) use the renderer's own pools.
// Deterministic: the same events, options and seed give the same keyframe order, levels,
// seeded Gaussians and trained map bit for bit (docs/mapping.md, "Determinism").

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mgso/camera/pinhole_camera.h"
#include "mgso/geometry/se3.h"
#include "mgso/image/image.h"
#include "mgso/mapping/mapper_options.h"
#include "mgso/mapping/seeding.h"
#include "mgso/odometry/odometry_events.h"
#include "mgso/splat/gaussians.h"
#include "mgso/splat/renderer.h"
#include "mgso/util/timer.h"

namespace mgso::mapping {

// What the last training iteration did.
struct MapperStepInfo {
  int segment = -1;
  int keyframe_id = -1;
  int level = 0;  // pyramid level (0: full resolution)
  int width = 0;  // of the rendered view
  int height = 0;
  double loss = 0.0;
  SE3d world_from_cam;    // the keyframe's pose used for the view
  int num_gaussians = 0;  // of the segment's map after the step
};

// A stored keyframe as the mapper sees it now.
struct MapperKeyframeInfo {
  int keyframe_id = 0;
  int frame_id = 0;
  double timestamp = 0.0;
  SE3d world_from_cam;  // current (the latest window update or final event)
  int uses = 0;         // training iterations on it so far
  int next_level = 0;   // pyramid level of its next use
  bool final = false;   // seeds no more (marginalized, or its segment closed)
};

struct MapperStats {
  int segments = 0;
  int keyframes = 0;   // all segments
  int iterations = 0;  // all segments
  // Iterations at each pyramid level, index = level (0: full resolution). [L + 1]
  std::vector<int> iterations_per_level;
  int seeding_passes = 0;           // passes that rendered alpha and tested their candidates
  int seeding_skipped = 0;          // update passes with fewer than min_new_points candidates
  int seeding_coalesced = 0;        // passes asked of a keyframe whose pass was still pending
  long long points_considered = 0;  // candidates tested
  long long points_covered = 0;     // … rejected, the map already covers them
  long long points_foreground = 0;  // … seeded although covered: in front of the map
  long long gaussians_seeded = 0;
  double seeding_ms = 0.0;  // total of the passes that ran
  int densify_steps = 0;
  long long cloned = 0;
  long long split = 0;
  long long pruned = 0;
  int pose_updates = 0;             // keyframe poses set by window updates and final events
  int gaussians_moved = 0;          // rows moved with their host keyframe (anchor_gaussians)
  int unknown_keyframe_events = 0;  // updates for keyframes never announced (ignored)
  int output_segment = -1;
  int output_gaussians = 0;
  double last_loss = 0.0;
};

class Mapper {
 public:
  // camera: the keyframe images' (undistorted pinhole) camera. Throws InputError for
  // invalid options or camera.
  Mapper(MapperOptions options, PinholeCamera camera);
  ~Mapper();
  Mapper(const Mapper&) = delete;
  Mapper& operator=(const Mapper&) = delete;

  // KeyframeEvent: stores the keyframe and seeds its points. WindowUpdateEvent: updates
  // the poses of the window's keyframes, then seeds their points (update passes).
  // KeyframeFinalEvent: final pose, final seeding pass. SegmentStartEvent: a new segment
  // (the previous one's keyframes seed no more: their window is gone).
  // FramePoseEvent: nothing (the mapper trains on keyframes only).
  // Each event's seeding passes run before Handle returns.
  void Handle(const odometry::OdometryEvent& event);

  // The same, but the seeding passes wait for SeedPending (or the next TrainStep), and the
  // passes asked of one keyframe meanwhile coalesce into one, with the points of the last
  // event that asked (a final pass stays final). A mapping thread that finds several window
  // updates queued then pays one pass per keyframe, not one per update: the seeding's cost
  // stays proportional to the training it can do.
  void Receive(const odometry::OdometryEvent& event);
  // Runs the passes Receive deferred, in the order they were first asked for.
  void SeedPending();
  int pending_seed_passes() const { return static_cast<int>(pending_.size()); }

  // SeedPending(), then one training iteration of the current segment (the latest one
  // announced), or, while
  // that has nothing to train, of the latest segment that has. False when no segment has
  // a keyframe and a Gaussian yet.
  bool TrainStep();
  // SeedPending(), then one iteration of a given segment (e.g. refinement of the output map
  // at the end).
  bool TrainStep(int segment);

  // Threads of every renderer (training and seeding), e.g. every core for the final
  // iterations once the stream has ended (0: one per hardware thread). Workers other than
  // the calling thread run at worker_priority (thread_priority.h): the real-time runner's
  // mapping thread gets helpers at its own low class.
  void SetRenderThreads(int n, std::string_view worker_priority = "normal");

  int iterations() const { return iterations_; }
  int num_keyframes() const;  // all segments
  int num_gaussians() const;  // of the output map
  // The output segment (most keyframes), −1 before the first keyframe.
  int output_segment() const;
  const splat::Gaussians& FinalMap() const;
  // The map of a segment (empty for an unknown one).
  const splat::Gaussians& Map(int segment) const;
  // The keyframe each row of Map(segment) is anchored to (the one that seeded it or its
  // parent); empty for an unknown segment.
  std::vector<std::int32_t> HostKeyframes(int segment) const;
  // A stable identity for each row of Map(segment): a Gaussian keeps its id while it trains
  // and through densification and pruning (which reorder rows); a clone or split child gets
  // a new one, and ids are never reused within a run (the live viewer sends what changed).
  std::vector<std::uint32_t> Ids(int segment) const;
  std::vector<int> segments() const;
  int current_segment() const { return current_segment_; }
  // A stored keyframe, if the segment holds it.
  std::optional<MapperKeyframeInfo> KeyframeInfo(int segment, int keyframe_id) const;
  // The keyframe ids of a segment, ascending.
  std::vector<int> KeyframeIds(int segment) const;

  // The map of `segment` rendered at full resolution from world_from_cam, clamped to
  // [0, 1] and rounded to 8 bits (the background where the segment has no map), in the
  // map's reference colours (ExposureOf relates them to a frame's).
  ImageRgb8 Render(int segment, const SE3d& world_from_cam);

  // How an image of the given brightness relates to the segment's map colours (image =
  // gain · map + offset, see MapperOptions::exposure); the identity while the segment has
  // no keyframe, for an unknown brightness, or with compensation off.
  splat::ColourAffine ExposureOf(int segment, const odometry::FrameBrightness& brightness) const;

  const MapperStepInfo& last_step() const { return last_step_; }
  MapperStats stats() const;
  // The mapper's own stages: "event.keyframe" (image, pyramid), "seed" (per pass that
  // ran), "seed.render_alpha", "train.level<l>" (whole iteration at level l).
  const TimingStats& timing() const { return timing_; }
  // The trainers' stages (render, loss, backward, adam, densify), all segments merged.
  TimingStats TrainerTiming() const;
  const MapperOptions& options() const { return options_; }
  const PinholeCamera& camera() const { return camera_; }

 private:
  struct TrainingKeyframe;
  struct Segment;

  void HandleEvent(const odometry::FramePoseEvent& event);
  void HandleEvent(const odometry::KeyframeEvent& event);
  void HandleEvent(const odometry::WindowUpdateEvent& event);
  void HandleEvent(const odometry::KeyframeFinalEvent& event);
  void HandleEvent(const odometry::SegmentStartEvent& event);
  // Records the pass (see Receive) with a copy of the points: at most one pending pass, and
  // one copy, per keyframe however long the passes wait.
  void RequestSeed(int segment, int keyframe_id, const std::vector<odometry::KeyframePoint>& points,
                   SeedPass pass);

  Segment& GetOrCreateSegment(int segment);
  Segment* FindSegment(int segment);
  const Segment* FindSegment(int segment) const;
  TrainingKeyframe* FindKeyframe(Segment& segment, int keyframe_id);
  void UpdatePose(Segment& segment, TrainingKeyframe& keyframe, const SE3d& world_from_cam,
                  const odometry::FrameBrightness& brightness);
  splat::ColourAffine ExposureOf(const Segment& segment,
                                 const odometry::FrameBrightness& brightness) const;
  void SeedKeyframe(Segment& segment, TrainingKeyframe& keyframe,
                    const std::vector<odometry::KeyframePoint>& points, SeedPass pass);
  void AddGaussians(Segment& segment, const splat::Gaussians& gaussians, int host);
  // The ids after a densification pass.
  void FollowDensification(const splat::DensifyResult& densify, std::vector<std::uint32_t>* ids);
  bool CanTrain(const Segment& segment) const;
  void EnsureTrainer(Segment& segment);
  float SceneExtent(const Segment& segment) const;
  // The training target of a keyframe at a level: [H·W·3] in [0, 1].
  const float* Target(const TrainingKeyframe& keyframe, int level);

  MapperOptions options_;
  ExposureMode exposure_mode_;  // options_.exposure, parsed
  PinholeCamera camera_;
  Seeder seeder_;
  splat::Renderer renderer_;       // evaluation renders
  splat::Renderer seed_renderer_;  // the seeding test's alpha (stops once it is reached)
  std::map<int, std::unique_ptr<Segment>> segments_;
  struct PendingSeed {
    int segment;
    int keyframe_id;
    std::vector<odometry::KeyframePoint> points;  // of the last event that asked
    SeedPass pass;
  };
  std::vector<PendingSeed> pending_;
  int current_segment_ = -1;
  int iterations_ = 0;
  std::uint32_t next_gaussian_id_ = 0;
  std::string render_priority_ = "normal";  // of the renderers' workers (SetRenderThreads)
  std::vector<float> full_target_;          // [H·W·3] scratch: a full-resolution target
  MapperStepInfo last_step_;
  MapperStats stats_;
  TimingStats timing_;
  splat::Gaussians empty_map_;
};

}  // namespace mgso::mapping
