#pragma once
// Quality settings of generated scenes: texture resolution and the lighting bake.

#include "mgso/synth/lighting.h"
#include "mgso/synth/texture_generators.h"

namespace mgso::synth {

struct SceneOptions {
  TextureResolution textures;
  LightingOptions lighting;

  template <typename V>
  void VisitFields(V&& v) {
    v("textures", textures);
    v("lighting", lighting);
  }
  void Validate() const {
    textures.Validate();
    lighting.Validate();
  }
};

}  // namespace mgso::synth
