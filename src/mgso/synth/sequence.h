#pragma once
// A synthetic sequence in memory: the scene, the looping trajectory, the renderer and the
// photometric camera, rendering frame i on request. The writer (sequence_writer.h) stores
// frames in a dataset layout; tests and the pipeline's built-in default can use frames
// directly, without files.

#include <memory>
#include <vector>

#include "mgso/io/dataset.h"
#include "mgso/synth/photometric_effects.h"
#include "mgso/synth/render_cache.h"
#include "mgso/synth/renderer.h"
#include "mgso/synth/scene.h"
#include "mgso/synth/synth_options.h"
#include "mgso/synth/trajectory.h"

namespace mgso {
class ThreadPool;
}  // namespace mgso

namespace mgso::synth {

struct SynthFrame {
  int index = 0;
  double timestamp = 0.0;  // start_time + index / fps, rounded to microseconds
  SE3d world_from_cam;     // ground truth at the timestamp (mid-exposure)
  double exposure_ms = 0.0;
  ImageRgb8 rgb;
  ImageF depth;  // metres along the optical axis; 0 where invalid
};

class SequenceGenerator {
 public:
  // Validates the options (InputError) and builds the scene and trajectory (seconds). With a
  // cache (render_cache.h), the scene's bake and rendered frames are read from it when
  // another process made them, and stored otherwise; the frames are the same bit for bit.
  explicit SequenceGenerator(const SynthOptions& options,
                             std::shared_ptr<const RenderCache> cache = nullptr);
  ~SequenceGenerator();
  SequenceGenerator(const SequenceGenerator&) = delete;
  SequenceGenerator& operator=(const SequenceGenerator&) = delete;

  // The options with the intrinsics resolved.
  const SynthOptions& options() const { return options_; }
  int size() const { return options_.frames; }
  const PinholeCamera& camera() const { return camera_; }
  const Scene& scene() const { return *scene_; }
  const LoopTrajectory& trajectory() const { return trajectory_; }
  const PhotometricCamera& photometric() const { return *photometric_; }
  const Renderer& renderer() const { return *renderer_; }
  // Poses of every frame, with the frames' timestamps.
  const std::vector<io::TimedPose>& ground_truth() const { return ground_truth_; }
  // Exposure time of frame i.
  double ExposureMs(int index) const;

  // Renders frame `index` (0-based, < size()).
  SynthFrame RenderFrame(int index) const;
  // The radiance and depth at any pose (through the cache when there is one).
  RadianceFrame RenderRadiance(const SE3d& world_from_cam) const;
  // The clean 8-bit image at any pose (Renderer::Render, through the cache).
  RenderedFrame RenderClean(const SE3d& world_from_cam) const;

 private:
  SynthOptions options_;
  PinholeCamera camera_;
  std::unique_ptr<ThreadPool> pool_;
  std::unique_ptr<Scene> scene_;
  LoopTrajectory trajectory_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<PhotometricCamera> photometric_;
  std::vector<io::TimedPose> ground_truth_;
  std::shared_ptr<const RenderCache> cache_;
  std::uint64_t view_key_ = 0;  // hash of what a view depends on besides its pose
};

}  // namespace mgso::synth
