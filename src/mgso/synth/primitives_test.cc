#include "mgso/synth/primitives.h"

#include <random>

#include <gtest/gtest.h>

#include "mgso/synth/bvh.h"
#include "mgso/synth/scene.h"

namespace mgso::synth {
namespace {

TEST(Primitives, BoxIsHitFromOutsideOnTheFacingFace) {
  const Primitive box = MakeBox("box", Vec3d(0, 0, 1), Vec3d(2, 2, 2));
  const auto hit = IntersectPrimitive(box, {Vec3d(-5, 0, 1), Vec3d(1, 0, 0)}, 0.0, 100.0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 4.0, 1e-12);
  EXPECT_EQ(hit->face, 0);  // −x
  EXPECT_FALSE(IntersectPrimitive(box, {Vec3d(-5, 0, 1), Vec3d(-1, 0, 0)}, 0.0, 100.0));
  EXPECT_FALSE(IntersectPrimitive(box, {Vec3d(-5, 0, 1), Vec3d(1, 0, 0)}, 0.0, 3.9));
}

TEST(Primitives, ShellIsHitFromInsideOnTheFarFace) {
  const Primitive room = MakeShell("room", Vec3d(0, 0, 1.5), Vec3d(6, 4, 3));
  const auto hit = IntersectPrimitive(room, {Vec3d(0, 0, 1.5), Vec3d(0, 1, 0)}, 0.0, 100.0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 2.0, 1e-12);
  EXPECT_EQ(hit->face, 3);  // +y
  // Seen from inside, the visible normal points into the room.
  EXPECT_TRUE(LocalSurfacePoint(room, 3, hit->p_local).normal.isApprox(-Vec3d::UnitY()));
  EXPECT_NEAR(SignedDistance(room, Vec3d(0, 0, 1.5)), 1.5, 1e-12);  // floor and ceiling
  EXPECT_LT(SignedDistance(room, Vec3d(0, 5, 1.5)), 0.0);
}

TEST(Primitives, CylinderSideAndCaps) {
  const Primitive c = MakeCylinder("pole", Vec3d(0, 0, 1), 0.1, 2.0);
  auto side = IntersectPrimitive(c, {Vec3d(-1, 0, 1.5), Vec3d(1, 0, 0)}, 0.0, 10.0);
  ASSERT_TRUE(side);
  EXPECT_EQ(side->face, kCylinderSide);
  EXPECT_NEAR(side->t, 0.9, 1e-12);
  auto top = IntersectPrimitive(c, {Vec3d(0.05, 0, 3), Vec3d(0, 0, -1)}, 0.0, 10.0);
  ASSERT_TRUE(top);
  EXPECT_EQ(top->face, kTopFace);
  EXPECT_NEAR(top->t, 1.0, 1e-12);
  EXPECT_FALSE(IntersectPrimitive(c, {Vec3d(-1, 0.2, 1.5), Vec3d(1, 0, 0)}, 0.0, 10.0));
  EXPECT_NEAR(SignedDistance(c, Vec3d(1, 0, 1)), 0.9, 1e-12);
  EXPECT_NEAR(SignedDistance(c, Vec3d(0, 0, 1)), -0.1, 1e-12);
}

// Pictures must appear upright and unmirrored: on a vertical face, u grows to the right of a
// viewer facing it and v grows downwards.
TEST(Primitives, SurfaceCoordinatesReadLikeAnImage) {
  const Primitive wall = MakeBox("wall", Vec3d(0, 0, 1), Vec3d(0.1, 2, 2));  // faces ±x
  // A viewer at +x looking along −x sees face 1 (+x); the viewer's right is
  // forward × up = (−x) × z = +y.
  const Vec3d top_right(0.05, 0.9, 1.9);
  const Vec3d bottom_left(0.05, -0.9, 0.1);
  const Vec3d local_tr = top_right - wall.centre;
  const Vec3d local_bl = bottom_left - wall.centre;
  const SurfacePoint tr = LocalSurfacePoint(wall, 1, local_tr);
  const SurfacePoint bl = LocalSurfacePoint(wall, 1, local_bl);
  EXPECT_GT(tr.uv.x(), bl.uv.x());  // right has larger u
  EXPECT_LT(tr.uv.y(), bl.uv.y());  // top has smaller v
  EXPECT_NEAR(tr.uv.x(), 1.9, 1e-12);
  EXPECT_NEAR(tr.uv.y(), 0.1, 1e-12);
  // (u, v, −normal) is right-handed like image axes and the viewing direction.
  EXPECT_TRUE(tr.tangent_u.cross(tr.tangent_v).isApprox(-tr.normal));
}

TEST(Primitives, LocalPointAtInvertsSurfaceCoordinates) {
  const Primitive box = MakeBox("box", Vec3d(1, 2, 0.5), Vec3d(0.8, 0.4, 1.0), 0.3);
  const Primitive cylinder = MakeCylinder("c", Vec3d(0, 0, 0.5), 0.2, 1.0);
  for (const Primitive* p : {&box, &cylinder}) {
    for (int face = 0; face < kMaxFaces; ++face) {
      if (!HasFace(*p, face)) continue;
      const FaceExtent extent = FaceSurfaceExtent(*p, face);
      for (const Vec2d& fraction : {Vec2d(0.1, 0.2), Vec2d(0.5, 0.5), Vec2d(0.9, 0.7)}) {
        const Vec2d uv = extent.size.cwiseProduct(fraction);
        const Vec3d local = LocalPointAt(*p, face, uv);
        EXPECT_TRUE(LocalSurfacePoint(*p, face, local).uv.isApprox(uv, 1e-12))
            << p->name << " face " << face;
        // The point lies on the surface.
        EXPECT_NEAR(SignedDistance(*p, p->centre + p->rotation * local), 0.0, 1e-12);
      }
    }
  }
}

TEST(Scene, BvhFindsTheSameHitsAsTestingEveryPrimitive) {
  Scene scene("random boxes");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  std::uniform_real_distribution<double> s(0.05, 1.0);
  scene.AddPrimitive(MakeShell("shell", Vec3d::Zero(), Vec3d::Constant(10.0)));
  for (int i = 0; i < 80; ++i) {
    if (i % 3 == 0) {
      scene.AddPrimitive(
          MakeCylinder("c", Vec3d(u(rng), u(rng), u(rng)), 0.5 * s(rng), 2 * s(rng)));
    } else {
      scene.AddPrimitive(
          MakeBox("b", Vec3d(u(rng), u(rng), u(rng)), Vec3d(s(rng), s(rng), s(rng)), u(rng)));
    }
  }
  LightingOptions lighting;
  lighting.lightmap_spacing_m = 1.0;
  lighting.ao_rays = 1;
  scene.Finalize(lighting);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const Ray ray{Vec3d(u(rng), u(rng), u(rng)), Vec3d(n(rng), n(rng), n(rng))};
    const auto hit = scene.Intersect(ray);
    double best = std::numeric_limits<double>::infinity();
    int best_primitive = -1;
    for (int p = 0; p < static_cast<int>(scene.primitives().size()); ++p) {
      if (auto h = IntersectPrimitive(scene.primitives()[p], ray, 1e-9, best)) {
        best = h->t;
        best_primitive = p;
      }
    }
    ASSERT_EQ(hit.has_value(), best_primitive >= 0);
    if (hit) {
      EXPECT_EQ(hit->primitive, best_primitive);
      EXPECT_DOUBLE_EQ(hit->t, best);
      EXPECT_EQ(scene.Occluded(ray, 1e-9, best * 1.001), true);
    }
  }
}

}  // namespace
}  // namespace mgso::synth
