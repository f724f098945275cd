#include "mgso/synth/primitives.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "mgso/util/error.h"

namespace mgso::synth {
namespace {

// The frame of a planar face: its centre, visible-side normal, tangents and extent.
struct PlanarFrame {
  Vec3d centre;
  Vec3d normal;
  Vec3d tangent_u;
  Vec3d tangent_v;
  Vec2d size;
};

PlanarFrame BoxFaceFrame(const Primitive& p, int face) {
  const int axis = face / 2;
  const double sign = face % 2 == 1 ? 1.0 : -1.0;
  PlanarFrame f;
  f.centre = Vec3d::Zero();
  f.centre[axis] = sign * p.half_size[axis];
  f.normal = Vec3d::Zero();
  f.normal[axis] = p.interior ? -sign : sign;
  if (axis < 2) {
    // Vertical face: v points down, u to the right of a viewer facing the visible side,
    // which makes (u, v, −normal) right-handed like image axes and the viewing direction.
    f.tangent_v = -Vec3d::UnitZ();
    f.tangent_u = Vec3d::UnitZ().cross(f.normal);
  } else {
    f.tangent_u = Vec3d::UnitX();
    f.tangent_v = f.tangent_u.cross(f.normal);
  }
  auto extent_along = [&](const Vec3d& t) {
    int i = 0;
    t.cwiseAbs().maxCoeff(&i);
    return 2.0 * p.half_size[i];
  };
  f.size = Vec2d(extent_along(f.tangent_u), extent_along(f.tangent_v));
  return f;
}

PlanarFrame CapFrame(const Primitive& p, int face) {
  const double sign = face == kTopFace ? 1.0 : -1.0;
  PlanarFrame f;
  f.centre = Vec3d(0, 0, sign * p.half_size.z());
  f.normal = Vec3d(0, 0, sign);
  f.tangent_u = Vec3d::UnitX();
  f.tangent_v = f.tangent_u.cross(f.normal);
  f.size = Vec2d::Constant(2.0 * p.half_size.x());
  return f;
}

PlanarFrame PlanarFaceFrame(const Primitive& p, int face) {
  return p.shape == Shape::kBox ? BoxFaceFrame(p, face) : CapFrame(p, face);
}

Mat3d RotationWithZAxis(const Vec3d& axis) {
  const Vec3d z = axis.normalized();
  const Vec3d helper = std::abs(z.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
  const Vec3d x = (helper - helper.dot(z) * z).normalized();
  Mat3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return r;
}

std::optional<LocalHit> IntersectBox(const Primitive& p, const Vec3d& o, const Vec3d& d,
                                     double t_min, double t_max) {
  double t_enter = -std::numeric_limits<double>::infinity();
  double t_exit = std::numeric_limits<double>::infinity();
  int enter_face = -1;
  int exit_face = -1;
  for (int a = 0; a < 3; ++a) {
    const double h = p.half_size[a];
    if (std::abs(d[a]) < 1e-300) {
      if (std::abs(o[a]) > h) return std::nullopt;
      continue;
    }
    const double inv = 1.0 / d[a];
    double t_lo = (-h - o[a]) * inv;
    double t_hi = (h - o[a]) * inv;
    // Moving towards +a the ray enters through the − face and leaves through the + face.
    int face_lo = 2 * a;
    int face_hi = 2 * a + 1;
    if (inv < 0.0) {
      std::swap(t_lo, t_hi);
      std::swap(face_lo, face_hi);
    }
    if (t_lo > t_enter) {
      t_enter = t_lo;
      enter_face = face_lo;
    }
    if (t_hi < t_exit) {
      t_exit = t_hi;
      exit_face = face_hi;
    }
  }
  if (t_enter > t_exit || enter_face < 0) return std::nullopt;
  if (t_enter > t_min && t_enter < t_max) return LocalHit{t_enter, enter_face, o + t_enter * d};
  if (t_exit > t_min && t_exit < t_max) return LocalHit{t_exit, exit_face, o + t_exit * d};
  return std::nullopt;
}

std::optional<LocalHit> IntersectCylinder(const Primitive& p, const Vec3d& o, const Vec3d& d,
                                          double t_min, double t_max) {
  const double r = p.half_size.x();
  const double h = p.half_size.z();
  double best = t_max;
  int best_face = -1;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-300) {
    const double b = o.x() * d.x() + o.y() * d.y();
    const double c = o.x() * o.x() + o.y() * o.y() - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0.0) {
      const double sq = std::sqrt(disc);
      // The numerically stable pair of roots.
      const double q = b >= 0.0 ? -(b + sq) : -(b - sq);
      double t0 = q / a;
      double t1 = q != 0.0 ? c / q : t0;
      if (t0 > t1) std::swap(t0, t1);
      for (const double t : {t0, t1}) {
        if (t > t_min && t < best && std::abs(o.z() + t * d.z()) <= h) {
          best = t;
          best_face = kCylinderSide;
          break;
        }
      }
    }
  }
  if (std::abs(d.z()) > 1e-300) {
    for (const int face : {kBottomFace, kTopFace}) {
      const double z = face == kTopFace ? h : -h;
      const double t = (z - o.z()) / d.z();
      if (t > t_min && t < best) {
        const double x = o.x() + t * d.x();
        const double y = o.y() + t * d.y();
        if (x * x + y * y <= r * r) {
          best = t;
          best_face = face;
        }
      }
    }
  }
  if (best_face < 0) return std::nullopt;
  return LocalHit{best, best_face, o + best * d};
}

}  // namespace

Primitive MakeBox(std::string name, const Vec3d& centre, const Vec3d& size, double yaw,
                  const FaceStyle& style) {
  MGSO_CHECK((size.array() > 0.0).all(), "box " << name << " has a non-positive size");
  Primitive p;
  p.name = std::move(name);
  p.shape = Shape::kBox;
  p.centre = centre;
  p.half_size = 0.5 * size;
  p.rotation = Eigen::AngleAxisd(yaw, Vec3d::UnitZ()).toRotationMatrix();
  p.faces.fill(style);
  return p;
}

Primitive MakeShell(std::string name, const Vec3d& centre, const Vec3d& size,
                    const FaceStyle& style) {
  Primitive p = MakeBox(std::move(name), centre, size, 0.0, style);
  p.interior = true;
  return p;
}

Primitive MakeCylinder(std::string name, const Vec3d& centre, double radius, double height,
                       const FaceStyle& style, const Vec3d& axis) {
  MGSO_CHECK(radius > 0.0 && height > 0.0, "cylinder " << name << " has a non-positive size");
  Primitive p;
  p.name = std::move(name);
  p.shape = Shape::kCylinder;
  p.centre = centre;
  p.half_size = Vec3d(radius, radius, 0.5 * height);
  p.rotation = RotationWithZAxis(axis);
  p.faces.fill(style);
  return p;
}

bool HasFace(const Primitive& primitive, int face) {
  if (face < 0 || face >= kMaxFaces) return false;
  if (primitive.shape == Shape::kBox) return true;
  return face == kCylinderSide || face == kBottomFace || face == kTopFace;
}

std::optional<LocalHit> IntersectPrimitive(const Primitive& primitive, const Ray& ray, double t_min,
                                           double t_max) {
  const Vec3d o = primitive.rotation.transpose() * (ray.origin - primitive.centre);
  const Vec3d d = primitive.rotation.transpose() * ray.direction;
  return primitive.shape == Shape::kBox ? IntersectBox(primitive, o, d, t_min, t_max)
                                        : IntersectCylinder(primitive, o, d, t_min, t_max);
}

SurfacePoint LocalSurfacePoint(const Primitive& primitive, int face, const Vec3d& p_local) {
  SurfacePoint s;
  if (primitive.shape == Shape::kCylinder && face == kCylinderSide) {
    const double r = primitive.half_size.x();
    const double phi = std::atan2(p_local.y(), p_local.x());
    s.uv = Vec2d((phi + kPi) * r, primitive.half_size.z() - p_local.z());
    s.normal = Vec3d(std::cos(phi), std::sin(phi), 0.0);
    s.tangent_u = Vec3d(-std::sin(phi), std::cos(phi), 0.0);
    s.tangent_v = -Vec3d::UnitZ();
    return s;
  }
  const PlanarFrame f = PlanarFaceFrame(primitive, face);
  const Vec3d q = p_local - f.centre;
  s.uv = Vec2d(q.dot(f.tangent_u) + 0.5 * f.size.x(), q.dot(f.tangent_v) + 0.5 * f.size.y());
  s.normal = f.normal;
  s.tangent_u = f.tangent_u;
  s.tangent_v = f.tangent_v;
  return s;
}

FaceExtent FaceSurfaceExtent(const Primitive& primitive, int face) {
  if (primitive.shape == Shape::kCylinder && face == kCylinderSide) {
    return {Vec2d(2.0 * kPi * primitive.half_size.x(), 2.0 * primitive.half_size.z()), true, false};
  }
  return {PlanarFaceFrame(primitive, face).size, false, true};
}

Vec3d LocalPointAt(const Primitive& primitive, int face, const Vec2d& uv) {
  if (primitive.shape == Shape::kCylinder && face == kCylinderSide) {
    const double r = primitive.half_size.x();
    const double phi = uv.x() / r - kPi;
    return Vec3d(r * std::cos(phi), r * std::sin(phi), primitive.half_size.z() - uv.y());
  }
  const PlanarFrame f = PlanarFaceFrame(primitive, face);
  return f.centre + (uv.x() - 0.5 * f.size.x()) * f.tangent_u +
         (uv.y() - 0.5 * f.size.y()) * f.tangent_v;
}

double SignedDistance(const Primitive& primitive, const Vec3d& p_world) {
  const Vec3d p = primitive.rotation.transpose() * (p_world - primitive.centre);
  if (primitive.shape == Shape::kBox) {
    const Vec3d q = p.cwiseAbs() - primitive.half_size;
    const double outside = q.cwiseMax(0.0).norm();
    const double inside = std::min(q.maxCoeff(), 0.0);
    const double d = outside + inside;
    return primitive.interior ? -d : d;
  }
  const double radial = std::hypot(p.x(), p.y()) - primitive.half_size.x();
  const double axial = std::abs(p.z()) - primitive.half_size.z();
  const double outside = std::hypot(std::max(radial, 0.0), std::max(axial, 0.0));
  return outside + std::min(std::max(radial, axial), 0.0);
}

Eigen::AlignedBox3d WorldBounds(const Primitive& primitive) {
  const Vec3d extent = primitive.rotation.cwiseAbs() * primitive.half_size;
  return Eigen::AlignedBox3d(primitive.centre - extent, primitive.centre + extent);
}

}  // namespace mgso::synth
