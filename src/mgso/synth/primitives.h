#pragma once
// The ray-traced primitives scenes are made of: oriented boxes (solid furniture, or a room
// shell seen from inside) and capped cylinders (legs, poles, lamps).
//
// Every face carries its own 2D surface coordinates (u, v) in metres, so that a texture's
// texel density is physical and the same on every surface. The coordinates are laid out as
// an image seen from the face's visible side: u to the right, v downwards (along −z, the
// local "up" axis, on vertical faces), so pictures are upright and not mirrored.

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mgso/geometry/types.h"

namespace mgso::synth {

struct Ray {
  Vec3d origin;
  Vec3d direction;  // need not be unit length; hit distances t are in units of it
};

enum class Shape { kBox, kCylinder };

// Face indices. Box: 0 −x, 1 +x, 2 −y, 3 +y, 4 −z (bottom), 5 +z (top), in local axes.
// Cylinder (axis local z): 0 the side, 4 the bottom cap, 5 the top cap.
inline constexpr int kMaxFaces = 6;
inline constexpr int kCylinderSide = 0;
inline constexpr int kBottomFace = 4;
inline constexpr int kTopFace = 5;

// How a face looks: reflectance = texture(u + offset) × tint, lit by the baked lighting; or,
// for an emissive face (a light panel, a screen, a window), radiance = texture × tint ×
// emission, unlit.
struct FaceStyle {
  int texture = -1;  // index into the scene's textures; -1: plain tint
  Eigen::Array3f tint = Eigen::Array3f::Ones();
  Eigen::Vector2d uv_offset = Eigen::Vector2d::Zero();  // metres
  bool emissive = false;
  float emission = 1.0f;
};

struct Primitive {
  std::string name;
  Shape shape = Shape::kBox;
  Mat3d rotation = Mat3d::Identity();  // world_from_local
  Vec3d centre = Vec3d::Zero();        // world
  // Box: half extents along local x, y, z. Cylinder: (radius, radius, half height).
  Vec3d half_size = Vec3d::Constant(0.5);
  // A box seen from inside (a room shell): its faces' visible side faces inwards.
  bool interior = false;
  std::array<FaceStyle, kMaxFaces> faces;
};

struct LocalHit {
  double t = 0.0;
  int face = 0;
  Vec3d p_local = Vec3d::Zero();
};

// Geometry of a face at a point, in local axes: surface coordinates (metres), the normal of
// the visible side, and the unit directions in which u and v grow.
struct SurfacePoint {
  Vec2d uv = Vec2d::Zero();
  Vec3d normal = Vec3d::UnitZ();
  Vec3d tangent_u = Vec3d::UnitX();
  Vec3d tangent_v = Vec3d::UnitY();
};

// The range of a face's surface coordinates: u in [0, size.x], v in [0, size.y].
struct FaceExtent {
  Vec2d size = Vec2d::Zero();
  bool wraps_u = false;  // cylinder side: u = 0 and u = size.x are the same line
  bool planar = true;
};

// A box of full size `size` centred at `centre`, turned by `yaw` radians about world +z.
Primitive MakeBox(std::string name, const Vec3d& centre, const Vec3d& size, double yaw = 0.0,
                  const FaceStyle& style = {});
// A room shell: the inside of an axis-aligned box.
Primitive MakeShell(std::string name, const Vec3d& centre, const Vec3d& size,
                    const FaceStyle& style = {});
// A cylinder along world +z (or along `axis`) centred at `centre`.
Primitive MakeCylinder(std::string name, const Vec3d& centre, double radius, double height,
                       const FaceStyle& style = {}, const Vec3d& axis = Vec3d::UnitZ());

bool HasFace(const Primitive& primitive, int face);

// Nearest intersection with t in (t_min, t_max), if any. A ray that starts inside a box hits
// the face it leaves through.
std::optional<LocalHit> IntersectPrimitive(const Primitive& primitive, const Ray& ray, double t_min,
                                           double t_max);

SurfacePoint LocalSurfacePoint(const Primitive& primitive, int face, const Vec3d& p_local);
FaceExtent FaceSurfaceExtent(const Primitive& primitive, int face);
// The local point of `face` at surface coordinates uv (the inverse of LocalSurfacePoint).
Vec3d LocalPointAt(const Primitive& primitive, int face, const Vec2d& uv);

// Distance from p_world to the primitive's surface, positive in free space (outside a solid,
// inside a shell), negative in the material.
double SignedDistance(const Primitive& primitive, const Vec3d& p_world);

Eigen::AlignedBox3d WorldBounds(const Primitive& primitive);

}  // namespace mgso::synth
