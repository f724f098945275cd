#pragma once
// The built-in scenes, by name:
//
//   room    (default) a furnished living room, 6 × 5 × 2.8 m: brick, wallpaper and plaster
//           walls, a plank floor, a tiled ceiling, shelves of books, cabinets, a sofa, tables,
//           cardboard boxes, posters and a window. Texture everywhere.
//   office  an office, 7 × 6 × 2.7 m, of large flat low-texture areas (evenly painted walls
//           and ceiling, plain desk tops) and thin objects (table and chair legs, lamp poles,
//           monitor edges, window blinds), with enough textured items (posters, a whiteboard,
//           a bookshelf, a rug, a patterned carpet) for photometric tracking.
//
// The seed varies the textures, colours and small layout details; the same name, seed and
// options always give the same scene.

#include <cstdint>
#include <string>
#include <vector>

#include "mgso/synth/scene.h"
#include "mgso/synth/scene_options.h"

namespace mgso {
class ThreadPool;
}  // namespace mgso

namespace mgso::synth {

class RenderCache;

std::vector<std::string> SceneNames();

// Throws InputError("scene <name>", ...) for an unknown name or invalid options. `pool`
// (optional) parallelizes texture generation and the lighting bake; the result does not
// depend on it. `cache` (optional) keeps the scene's bake (textures, lighting) for the next
// process that builds the same scene (render_cache.h); the result does not depend on it.
Scene MakeScene(const std::string& name, std::uint64_t seed, const SceneOptions& options = {},
                ThreadPool* pool = nullptr, const RenderCache* cache = nullptr);

// The builders behind MakeScene.
Scene MakeRoomScene(std::uint64_t seed, const SceneOptions& options, ThreadPool* pool,
                    const RenderCache* cache = nullptr);
Scene MakeOfficeScene(std::uint64_t seed, const SceneOptions& options, ThreadPool* pool,
                      const RenderCache* cache = nullptr);

}  // namespace mgso::synth
