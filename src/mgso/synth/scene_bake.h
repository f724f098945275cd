#pragma once
// A scene's bake as bytes for the render cache (render_cache.h): its generated textures
// (each texture's finest level and mapping; the mip chain is rebuilt the same way) and its
// baked lightmaps.

#include <string>
#include <vector>

#include "mgso/synth/lightmap.h"
#include "mgso/synth/scene.h"
#include "mgso/synth/texture.h"

namespace mgso::synth {

std::string WriteSceneBake(const Scene& scene);
// False (and the outputs unspecified) for a short, damaged or foreign record.
bool ReadSceneBake(const std::string& bytes, std::vector<Texture>* textures,
                   std::vector<Lightmap>* lightmaps);

}  // namespace mgso::synth
