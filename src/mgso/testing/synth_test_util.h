#pragma once
// Shared fixtures of the synth tests: scenes at a reduced quality that builds in a fraction
// of a second (coarser textures, a quick lighting bake), built once per test binary.

#include <map>
#include <memory>
#include <string>

#include "mgso/synth/scene_library.h"
#include "mgso/synth/synth_options.h"

namespace mgso::synth::testing {

inline SceneOptions FastQuality() {
  SceneOptions options;
  options.textures.texel_m = 0.008;
  options.textures.detail_texel_m = 0.005;
  options.lighting.lightmap_spacing_m = 0.1;
  options.lighting.ao_rays = 8;
  options.lighting.light_samples = 4;
  return options;
}

// A short, small sequence at FastQuality() on two threads (fast enough for unit tests).
inline SynthOptions SmallSequence(int frames = 30, int width = 96, int height = 72) {
  SynthOptions options;
  options.frames = frames;
  options.width = width;
  options.height = height;
  options.quality = FastQuality();
  options.threads = 2;
  return options;
}

// The named scene with seed 7 at FastQuality(), built on first use.
inline const Scene& CachedScene(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Scene>> scenes;
  auto& scene = scenes[name];
  if (!scene) scene = std::make_unique<Scene>(MakeScene(name, 7, FastQuality()));
  return *scene;
}

// A camera looking from `eye` towards `target`, world z up.
inline SE3d LookAt(const Vec3d& eye, const Vec3d& target) {
  const Vec3d forward = (target - eye).normalized();
  const Vec3d right = forward.cross(Vec3d::UnitZ()).normalized();
  Mat3d r;
  r.col(0) = right;
  r.col(1) = forward.cross(right);
  r.col(2) = forward;
  return SE3d(SO3d::FromMatrix(r), eye);
}

}  // namespace mgso::synth::testing
