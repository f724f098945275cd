#pragma once
// A synthetic sequence in memory: the scene, the looping trajectory, the renderer and the
// photometric camera, rendering frame i on request. The writer (sequence_writer.h) stores
// frames in a dataset layout; tests and the pipeline's built-in default can use frames
// directly, without files.

#include <memory>
#include <vector>

#include "mgso/io/dataset.h"
#include "mgso/synth/photometric_effects.h"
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
  // Validates the options (InputError) and builds the scene and trajectory (about a second).
  explicit SequenceGenerator(const SynthOptions& options);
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

 private:
  SynthOptions options_;
  PinholeCamera camera_;
  std::unique_ptr<ThreadPool> pool_;
  std::unique_ptr<Scene> scene_;
  LoopTrajectory trajectory_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<PhotometricCamera> photometric_;
  std::vector<io::TimedPose> ground_truth_;
};

}  // namespace mgso::synth
