#pragma once
// A synthetic scene: textured primitives, area lights and their baked lighting, and the
// region the camera may move in. Scenes are built by MakeScene (scene_library.h) or by hand
// (tests), then Finalize()d, after which they are immutable and safe to query from many
// threads.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "mgso/synth/bvh.h"
#include "mgso/synth/lighting.h"
#include "mgso/synth/lightmap.h"
#include "mgso/synth/primitives.h"
#include "mgso/synth/texture.h"

namespace mgso {
class ThreadPool;
}  // namespace mgso

namespace mgso::synth {

struct SceneHit {
  double t = 0.0;  // ray parameter (the depth for camera rays with direction z = 1)
  int primitive = -1;
  int face = -1;
  Vec3d p_local = Vec3d::Zero();
};

// Where trajectories may go: positions within centre ± half_range, looking around a base
// direction. Scenes keep this region at least a comfortable distance from every surface.
struct CameraRegion {
  Vec3d centre = Vec3d(0, 0, 1.4);
  Vec3d half_range = Vec3d(0.5, 0.5, 0.1);
  // Base viewing direction: yaw about world +z from +x, and how far a trajectory may choose
  // its own base yaw from it.
  double yaw_deg = 90.0;
  double yaw_spread_deg = 180.0;
  double pitch_deg = -8.0;  // nominal pitch (negative: looking slightly down)
};

class Scene {
 public:
  explicit Scene(std::string name = "custom");

  // --- Building (before Finalize) ---
  int AddTexture(Texture texture);
  int AddPrimitive(Primitive primitive);
  void AddLight(const AreaLight& light);
  void set_camera_region(const CameraRegion& region) { camera_region_ = region; }
  // Builds the acceleration structure and bakes the lighting. Throws InternalError when a
  // face refers to a missing texture.
  void Finalize(const LightingOptions& lighting, ThreadPool* pool = nullptr);
  // Finalize with lightmaps baked before (the render cache's copy of this scene's bake, one
  // per SurfaceId).
  void FinalizeWithLightmaps(std::vector<Lightmap> lightmaps);

  // --- Queries ---
  const std::string& name() const { return name_; }
  bool finalized() const { return finalized_; }
  const std::vector<Primitive>& primitives() const { return primitives_; }
  const std::vector<Texture>& textures() const { return textures_; }
  const std::vector<AreaLight>& lights() const { return lights_; }
  const std::vector<Lightmap>& lightmaps() const { return lightmaps_; }
  const CameraRegion& camera_region() const { return camera_region_; }
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }
  static int SurfaceId(int primitive, int face) { return primitive * kMaxFaces + face; }
  // Indices of the primitives seen from inside (room shells).
  const std::vector<int>& shells() const { return shells_; }
  const Lightmap& lightmap(int primitive, int face) const {
    return lightmaps_[static_cast<std::size_t>(SurfaceId(primitive, face))];
  }

  // Nearest hit with t in (t_min, t_max).
  std::optional<SceneHit> Intersect(const Ray& ray, double t_min = 1e-9,
                                    double t_max = std::numeric_limits<double>::infinity()) const;
  // True if anything lies on the ray with t in (t_min, t_max) (shadow rays).
  bool Occluded(const Ray& ray, double t_min, double t_max) const;
  // Distance from p_world to the nearest surface; negative inside solid geometry or outside
  // the room.
  double Clearance(const Vec3d& p_world) const;

  // Reflectance at a surface point (or the emitted radiance of an emissive face), filtered
  // over the sample footprint spanned by duv_dx and duv_dy (metres, see
  // Texture::LevelOfDetail).
  Eigen::Array3f SurfaceColour(int primitive, int face, const Vec2d& uv, const Vec2d& duv_dx,
                               const Vec2d& duv_dy) const;
  // The same in two steps, for samples that share one footprint.
  float SurfaceLevelOfDetail(int primitive, int face, const Vec2d& duv_dx,
                             const Vec2d& duv_dy) const;
  Eigen::Array3f SurfaceColour(int primitive, int face, const Vec2d& uv, float lod) const;

 private:
  std::string name_;
  std::vector<Primitive> primitives_;
  std::vector<Texture> textures_;
  std::vector<AreaLight> lights_;
  CameraRegion camera_region_;
  std::vector<int> shells_;  // interior primitives, tested for every ray
  std::vector<int> solids_;  // the rest, in the BVH
  Bvh bvh_;
  std::vector<Lightmap> lightmaps_;
  Eigen::AlignedBox3d bounds_;
  bool finalized_ = false;

  void IndexPrimitives();  // bounds, shells and the BVH of the solids
};

}  // namespace mgso::synth
