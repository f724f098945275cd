#pragma once
// Everything that defines a synthetic sequence. The same options (seed included) always give
// the same images, depth and poses, whatever the number of threads.

#include <cstdint>
#include <string>
#include <vector>

#include "mgso/camera/pinhole_camera.h"
#include "mgso/synth/photometric_effects.h"
#include "mgso/synth/renderer.h"
#include "mgso/synth/scene_options.h"
#include "mgso/synth/trajectory.h"

namespace mgso::synth {

// Pinhole intrinsics; 0 (focal lengths) and negative (principal point) mean automatic:
// fx = fy = 500 · width / 640 (a 65° horizontal field of view, like TUM's and EuRoC's
// cameras), cx = (width − 1) / 2, cy = (height − 1) / 2 (the image centre with pixel centres
// at integer coordinates).
struct IntrinsicsOptions {
  double fx = 0.0;
  double fy = 0.0;
  double cx = -1.0;
  double cy = -1.0;

  template <typename V>
  void VisitFields(V&& v) {
    v("fx", fx);
    v("fy", fy);
    v("cx", cx);
    v("cy", cy);
  }
};

struct SynthOptions {
  std::string scene = "room";  // see SceneNames()
  std::string format = "tum";  // tum, dso, replica or kitti (see sequence_writer.h)
  int frames = 300;
  int width = 640;
  int height = 480;
  double fps = 30.0;
  std::int64_t seed = 0;    // varies textures, colours, layout details, trajectory and noise
  double start_time = 1.0;  // timestamp of the first frame (s)
  int threads = 0;          // 0: one per core; never changes the result
  IntrinsicsOptions camera;
  SceneOptions quality;
  RenderOptions render;
  TrajectoryOptions trajectory;
  PhotometricOptions photometric;

  template <typename V>
  void VisitFields(V&& v) {
    v("scene", scene);
    v("format", format);
    v("frames", frames);
    v("width", width);
    v("height", height);
    v("fps", fps);
    v("seed", seed);
    v("start_time", start_time);
    v("threads", threads);
    v("camera", camera);
    v("quality", quality);
    v("render", render);
    v("trajectory", trajectory);
    v("photometric", photometric);
  }
  // Throws InputError naming the option.
  void Validate() const;
  // A copy with the automatic intrinsics replaced by their values (what is written out).
  SynthOptions Resolved() const;
  PinholeCamera Camera() const;
  // The loop period: frames / fps.
  double duration_s() const { return frames / fps; }
};

std::vector<std::string> SequenceFormats();

}  // namespace mgso::synth
