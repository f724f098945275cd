#include "mgso/synth/scene.h"

#include <algorithm>
#include <utility>

#include "mgso/util/error.h"

namespace mgso::synth {

Scene::Scene(std::string name) : name_(std::move(name)) {}

int Scene::AddTexture(Texture texture) {
  MGSO_CHECK(!finalized_, "scene " << name_ << " is already finalized");
  textures_.push_back(std::move(texture));
  return static_cast<int>(textures_.size()) - 1;
}

int Scene::AddPrimitive(Primitive primitive) {
  MGSO_CHECK(!finalized_, "scene " << name_ << " is already finalized");
  MGSO_CHECK(!(primitive.interior && primitive.shape != Shape::kBox),
             "only boxes can be seen from inside (" << primitive.name << ")");
  primitives_.push_back(std::move(primitive));
  return static_cast<int>(primitives_.size()) - 1;
}

void Scene::AddLight(const AreaLight& light) {
  MGSO_CHECK(!finalized_, "scene " << name_ << " is already finalized");
  lights_.push_back(light);
}

void Scene::Finalize(const LightingOptions& lighting, ThreadPool* pool) {
  IndexPrimitives();
  lightmaps_ = BakeLightmaps(*this, lighting, pool);
  finalized_ = true;
}

void Scene::FinalizeWithLightmaps(std::vector<Lightmap> lightmaps) {
  MGSO_CHECK(lightmaps.size() == primitives_.size() * kMaxFaces,
             "scene " << name_ << ": " << lightmaps.size() << " lightmaps for "
                      << primitives_.size() << " primitives");
  IndexPrimitives();
  lightmaps_ = std::move(lightmaps);
  finalized_ = true;
}

void Scene::IndexPrimitives() {
  MGSO_CHECK(!finalized_, "scene " << name_ << " is already finalized");
  std::vector<Eigen::AlignedBox3d> solid_bounds;
  bounds_.setEmpty();
  for (int i = 0; i < static_cast<int>(primitives_.size()); ++i) {
    const Primitive& p = primitives_[i];
    for (int f = 0; f < kMaxFaces; ++f) {
      if (!HasFace(p, f)) continue;
      const int texture = p.faces[f].texture;
      MGSO_CHECK(texture < static_cast<int>(textures_.size()),
                 p.name << " face " << f << " refers to missing texture " << texture);
    }
    bounds_.extend(WorldBounds(p));
    if (p.interior) {
      shells_.push_back(i);
    } else {
      solids_.push_back(i);
      solid_bounds.push_back(WorldBounds(p));
    }
  }
  bvh_ = Bvh(solid_bounds);
}

std::optional<SceneHit> Scene::Intersect(const Ray& ray, double t_min, double t_max) const {
  std::optional<SceneHit> best;
  double limit = t_max;
  auto test = [&](int index, double& lim) {
    if (const auto hit = IntersectPrimitive(primitives_[index], ray, t_min, lim)) {
      lim = hit->t;
      best = SceneHit{hit->t, index, hit->face, hit->p_local};
    }
  };
  for (const int index : shells_) test(index, limit);
  bvh_.Traverse(ray, limit, [&](int item, double& lim) { test(solids_[item], lim); });
  return best;
}

bool Scene::Occluded(const Ray& ray, double t_min, double t_max) const {
  for (const int index : shells_) {
    if (IntersectPrimitive(primitives_[index], ray, t_min, t_max)) return true;
  }
  bool hit_any = false;
  double limit = t_max;
  bvh_.Traverse(ray, limit, [&](int item, double& lim) {
    if (hit_any) return;
    if (IntersectPrimitive(primitives_[solids_[item]], ray, t_min, lim)) {
      hit_any = true;
      lim = -1.0;  // prunes the rest of the traversal
    }
  });
  return hit_any;
}

double Scene::Clearance(const Vec3d& p_world) const {
  double d = std::numeric_limits<double>::infinity();
  for (const Primitive& p : primitives_) d = std::min(d, SignedDistance(p, p_world));
  return d;
}

float Scene::SurfaceLevelOfDetail(int primitive, int face, const Vec2d& duv_dx,
                                  const Vec2d& duv_dy) const {
  const int texture = primitives_[primitive].faces[face].texture;
  return texture >= 0 ? textures_[texture].LevelOfDetail(duv_dx, duv_dy) : 0.0f;
}

Eigen::Array3f Scene::SurfaceColour(int primitive, int face, const Vec2d& uv, float lod) const {
  const FaceStyle& style = primitives_[primitive].faces[face];
  Eigen::Array3f colour = style.tint;
  if (style.texture >= 0) {
    const Vec2d st = uv + style.uv_offset;
    colour *= textures_[style.texture].Sample(st.x(), st.y(), lod);
  }
  if (style.emissive) colour *= style.emission;
  return colour;
}

Eigen::Array3f Scene::SurfaceColour(int primitive, int face, const Vec2d& uv, const Vec2d& duv_dx,
                                    const Vec2d& duv_dy) const {
  return SurfaceColour(primitive, face, uv, SurfaceLevelOfDetail(primitive, face, duv_dx, duv_dy));
}

}  // namespace mgso::synth
