#include "mgso/synth/scene_builder.h"

#include <cmath>
#include <optional>
#include <utility>

#include "mgso/synth/render_cache.h"
#include "mgso/synth/scene_bake.h"
#include "mgso/util/options.h"
#include "mgso/util/thread_pool.h"

namespace mgso::synth {

SceneBuilder::SceneBuilder(std::string name, std::uint64_t seed, const SceneOptions& options)
    : scene_(std::move(name)),
      options_(options),
      rng_(Rng(seed).Fork(0x5ce7e)),
      texture_seed_(HashCombine(seed, 0x7e87u)) {}

int SceneBuilder::AddTexture(TextureMaker maker) {
  makers_.push_back(std::move(maker));
  return static_cast<int>(makers_.size()) - 1;
}

FaceStyle SceneBuilder::Style(int texture, const Colour& tint, bool random_offset) {
  FaceStyle style;
  style.texture = texture;
  style.tint = tint;
  if (random_offset) {
    const double period = options_.textures.period_m;
    style.uv_offset = Vec2d(rng_.Uniform(0.0, period), rng_.Uniform(0.0, period));
  }
  return style;
}

FaceStyle SceneBuilder::Plain(const Colour& colour) {
  FaceStyle style;
  style.tint = colour;
  return style;
}

FaceStyle SceneBuilder::Emissive(int texture, float emission) {
  FaceStyle style;
  style.texture = texture;
  style.emissive = true;
  style.emission = emission;
  return style;
}

int SceneBuilder::Add(Primitive primitive) {
  primitives_.push_back(std::move(primitive));
  return static_cast<int>(primitives_.size()) - 1;
}

std::vector<Texture> SceneBuilder::MakeTextures(ThreadPool* pool) const {
  std::vector<Texture> textures(makers_.size());
  auto make = [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      textures[i] = makers_[i](Rng(HashCombine(texture_seed_, static_cast<std::uint64_t>(i))),
                               options_.textures);
    }
  };
  if (pool != nullptr) {
    pool->ParallelFor(0, static_cast<int>(makers_.size()), 1, make);
  } else {
    make(0, static_cast<int>(makers_.size()));
  }
  return textures;
}

// Everything the bake depends on: the scene's name and seed (its layout and textures), the
// quality options, and the primitives' number and names (a cross-check).
std::uint64_t SceneBuilder::BakeKey() const {
  std::string text = scene_.name() + "\n" + std::to_string(texture_seed_) + "\n" +
                     std::to_string(makers_.size()) + "\n";
  for (const auto& [key, value] : FlattenOptions(options_)) text += key + "=" + value + "\n";
  for (const Primitive& p : primitives_) text += p.name + "\n";
  return HashBytes(text);
}

Scene SceneBuilder::Build(ThreadPool* pool, const RenderCache* cache) {
  const std::uint64_t key = cache != nullptr ? BakeKey() : 0;
  std::vector<Texture> textures;
  std::vector<Lightmap> lightmaps;
  const std::optional<std::string> bake =
      cache != nullptr ? cache->Load("scene", key) : std::nullopt;
  const bool cached = bake && ReadSceneBake(*bake, &textures, &lightmaps) &&
                      textures.size() == makers_.size() &&
                      lightmaps.size() == primitives_.size() * kMaxFaces;
  if (!cached) textures = MakeTextures(pool);
  for (Texture& texture : textures) scene_.AddTexture(std::move(texture));
  for (Primitive& primitive : primitives_) scene_.AddPrimitive(std::move(primitive));
  primitives_.clear();
  if (cached) {
    scene_.FinalizeWithLightmaps(std::move(lightmaps));
  } else {
    scene_.Finalize(options_.lighting, pool);
    if (cache != nullptr) cache->Store("scene", key, WriteSceneBake(scene_));
  }
  return std::move(scene_);
}

Vec3d Placement::operator()(const Vec3d& local) const {
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  return origin + Vec3d(c * local.x() - s * local.y(), s * local.x() + c * local.y(), local.z());
}

Primitive Placement::Box(std::string name, const Vec3d& local, const Vec3d& size,
                         const FaceStyle& style) const {
  return MakeBox(std::move(name), (*this)(local), size, yaw, style);
}

Primitive Placement::Cylinder(std::string name, const Vec3d& local, double radius, double height,
                              const FaceStyle& style) const {
  return MakeCylinder(std::move(name), (*this)(local), radius, height, style);
}

}  // namespace mgso::synth
