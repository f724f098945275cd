#pragma once
// Helpers for writing scenes: a builder that registers textures to be generated later (in
// parallel, each from its own random stream, so the result does not depend on scheduling),
// hands out face styles, and places parts of furniture in a local frame.

#include <functional>
#include <string>
#include <vector>

#include "mgso/synth/random.h"
#include "mgso/synth/scene.h"
#include "mgso/synth/scene_options.h"
#include "mgso/synth/texture_generators.h"

namespace mgso::synth {

class RenderCache;

class SceneBuilder {
 public:
  using TextureMaker = std::function<Texture(Rng, const TextureResolution&)>;

  SceneBuilder(std::string name, std::uint64_t seed, const SceneOptions& options);

  // Layout decisions draw from this stream.
  Rng& rng() { return rng_; }
  const SceneOptions& options() const { return options_; }

  // Registers a texture and returns the index it will have.
  int AddTexture(TextureMaker maker);
  // A style with `texture`; tileable textures get a random offset so that faces sharing a
  // texture do not show the same patch.
  FaceStyle Style(int texture, const Colour& tint = Colour::Ones(), bool random_offset = true);
  static FaceStyle Plain(const Colour& colour);
  FaceStyle Emissive(int texture, float emission);

  int Add(Primitive primitive);
  // A primitive added before (to adjust a face).
  Primitive& primitive(int index) { return primitives_.at(static_cast<std::size_t>(index)); }
  void AddLight(const AreaLight& light) { scene_.AddLight(light); }
  void set_camera_region(const CameraRegion& region) { scene_.set_camera_region(region); }

  // Generates the textures, bakes the lighting and returns the finished scene. With a
  // cache, a bake of the same scene (name, seed, options, primitives) is read instead, and a
  // new bake is stored.
  Scene Build(ThreadPool* pool, const RenderCache* cache = nullptr);

 private:
  Scene scene_;
  SceneOptions options_;
  Rng rng_;
  std::uint64_t texture_seed_;
  std::vector<TextureMaker> makers_;
  std::vector<Primitive> primitives_;

  std::uint64_t BakeKey() const;
  std::vector<Texture> MakeTextures(ThreadPool* pool) const;
};

// Placement in the frame of a piece of furniture standing at `origin` (on the floor),
// turned by `yaw` about +z: local x along its width, y along its depth (front at −y), z up.
struct Placement {
  Vec3d origin = Vec3d::Zero();
  double yaw = 0.0;

  Vec3d operator()(const Vec3d& local) const;
  // A box part whose centre is at `local` and whose axes follow the furniture's.
  Primitive Box(std::string name, const Vec3d& local, const Vec3d& size,
                const FaceStyle& style) const;
  Primitive Cylinder(std::string name, const Vec3d& local, double radius, double height,
                     const FaceStyle& style) const;
};

}  // namespace mgso::synth
