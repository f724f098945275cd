#include "mgso/mapping/seeding.h"

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/mapping/mapper.h"
#include "mgso/util/error.h"
#include "mgso/util/random.h"

namespace mgso::mapping {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;
constexpr double kPlaneDepth = 2.0;

PinholeCamera TestCamera() {
  PinholeCamera camera;
  camera.width = kWidth;
  camera.height = kHeight;
  camera.fx = camera.fy = 125.0;
  camera.cx = 79.5;
  camera.cy = 59.5;
  return camera;
}

// A rotated and shifted keyframe pose, so that positions test the whole transform.
SE3d TestPose(double shift_x = 0.0) {
  return SE3d(SO3d::Exp(Vec3d(0.1, -0.2, 0.05)), Vec3d(0.3 + shift_x, -0.1, 0.4));
}

// Points of a fronto-parallel plane at kPlaneDepth on a grid of `stride` pixels from
// `offset`, random colours.
std::vector<odometry::KeyframePoint> PlanePoints(int stride, float offset, std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<odometry::KeyframePoint> points;
  for (float y = offset; y < kHeight; y += static_cast<float>(stride)) {
    for (float x = offset; x < kWidth; x += static_cast<float>(stride)) {
      odometry::KeyframePoint p;
      p.u = x;
      p.v = y;
      p.idepth = static_cast<float>(1.0 / kPlaneDepth);
      p.idepth_hessian = 100.0f;
      for (float& c : p.rgb) c = static_cast<float>(rng.Below(256)) / 255.0f;
      points.push_back(p);
    }
  }
  return points;
}

odometry::KeyframeEvent Keyframe(int id, const SE3d& pose,
                                 std::vector<odometry::KeyframePoint> points) {
  odometry::KeyframeEvent event;
  event.keyframe_id = id;
  event.frame_id = 10 * id;
  event.world_from_cam = pose;
  event.rgb = std::make_shared<const ImageRgb8>(kWidth, kHeight, std::uint8_t{128});
  event.points = std::move(points);
  return event;
}

MapperOptions SeedEverything() {
  MapperOptions options;
  options.seeding.min_new_points = 1;
  return options;
}

TEST(Seeding, PointInWorldIsHostPoseTimesUnprojectedPoint) {
  const PinholeCamera camera = TestCamera();
  odometry::KeyframePoint p;
  p.u = 12.25f;
  p.v = 100.5f;
  p.idepth = 0.4f;
  const double depth = 1.0 / static_cast<double>(p.idepth);
  const Vec3d expected = TestPose() * Vec3d((12.25 - camera.cx) / camera.fx * depth,
                                            (100.5 - camera.cy) / camera.fy * depth, depth);
  EXPECT_LT((PointInWorld(TestPose(), camera, p) - expected).norm(), 1e-12);
}

TEST(Seeding, AlphaAtPointReadsTheCoarsePixelCoveringThePoint) {
  splat::RenderOutput render;
  render.width = 40;
  render.height = 30;
  render.alpha.assign(40 * 30, 0.0f);
  render.alpha[7 * 40 + 5] = 0.75f;
  // Level-2 pixel (5, 7) covers full-resolution pixels 20..23 × 28..31.
  EXPECT_EQ(AlphaAtPoint(render, 2, 21.0f, 29.0f), 0.75f);
  EXPECT_EQ(AlphaAtPoint(render, 2, 22.4f, 30.9f), 0.75f);
  EXPECT_EQ(AlphaAtPoint(render, 2, 25.0f, 29.0f), 0.0f);
  EXPECT_EQ(AlphaAtPoint(render, 2, -50.0f, 1e6f), 0.0f);  // clamped, no out-of-bounds read
}

TEST(Seeding, EmptyMapSeedsEveryValidPointAtItsExactPosition) {
  Mapper mapper(SeedEverything(), TestCamera());
  std::vector<odometry::KeyframePoint> points = PlanePoints(4, 1.0f, 1);
  const std::size_t valid = points.size();
  // Invalid points: no depth, behind the camera, not finite, outside the image.
  odometry::KeyframePoint bad = points.front();
  for (const float idepth : {0.0f, -1.0f, std::numeric_limits<float>::quiet_NaN(),
                             std::numeric_limits<float>::infinity()}) {
    bad.idepth = idepth;
    points.push_back(bad);
  }
  bad = points.front();
  bad.u = -3.0f;
  points.push_back(bad);
  bad.u = kWidth + 1.0f;
  points.push_back(bad);

  mapper.Handle(Keyframe(1, TestPose(), points));
  const splat::Gaussians& map = mapper.Map(0);
  ASSERT_EQ(map.size(), static_cast<int>(valid));
  EXPECT_EQ(mapper.stats().gaussians_seeded, static_cast<long long>(valid));
  const float opacity = SeedEverything().seeding.gaussians.initial_opacity;
  const float opacity_logit = std::log(opacity / (1.0f - opacity));
  for (int i = 0; i < map.size(); ++i) {
    const odometry::KeyframePoint& p = points[static_cast<std::size_t>(i)];
    const Vec3f expected = PointInWorld(TestPose(), TestCamera(), p).cast<float>();
    for (int d = 0; d < 3; ++d) {
      ASSERT_EQ(map.position[3 * i + d], expected[d]) << i;
      EXPECT_NEAR(map.color[3 * i + d], (p.rgb[static_cast<std::size_t>(d)] - 0.5f) / splat::kShC0,
                  1e-6f);
    }
    EXPECT_EQ(map.rotation[4 * i], 1.0f);
    EXPECT_NEAR(map.opacity_logit[i], opacity_logit, 1e-6f);
  }
  // Isotropic scale = √(mean squared distance to the 3 nearest points): the grid spacing
  // 4 px · 2 m / 125 px in the plane's interior.
  const int interior = 10 * 40 + 20;
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(std::exp(map.log_scale[3 * interior + d]), 4.0 * kPlaneDepth / 125.0, 1e-4);
  }
}

// Sparse points (16 px apart) get 3DGS's neighbour scale up to max_pixel_scale pixels of
// their keyframe, and the full neighbour scale without the cap.
TEST(Seeding, InitialScaleIsCappedInPixels) {
  const std::vector<odometry::KeyframePoint> points = PlanePoints(16, 1.0f, 9);
  const int interior = 3 * 10 + 5;  // 10 points a row
  MapperOptions options = SeedEverything();
  options.seeding.max_pixel_scale = 10.0;
  Mapper capped(options, TestCamera());
  capped.Handle(Keyframe(1, TestPose(), points));
  options.seeding.max_pixel_scale = 0.0;
  Mapper uncapped(options, TestCamera());
  uncapped.Handle(Keyframe(1, TestPose(), points));
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(std::exp(capped.Map(0).log_scale[3 * interior + d]), 10.0 * kPlaneDepth / 125.0,
                1e-4);
    EXPECT_NEAR(std::exp(uncapped.Map(0).log_scale[3 * interior + d]), 16.0 * kPlaneDepth / 125.0,
                1e-4);
  }
  options.seeding.max_pixel_scale = -1.0;
  EXPECT_THROW(Mapper(options, TestCamera()), InputError);
}

TEST(Seeding, SeedingTheSameKeyframeAgainSeedsNothing) {
  Mapper mapper(SeedEverything(), TestCamera());
  const std::vector<odometry::KeyframePoint> points = PlanePoints(4, 1.0f, 2);
  mapper.Handle(Keyframe(1, TestPose(), points));
  const int seeded = mapper.Map(0).size();
  ASSERT_GT(seeded, 0);

  odometry::WindowUpdateEvent update;
  update.keyframes.push_back({1, TestPose(), points, {}});
  mapper.Handle(update);
  EXPECT_EQ(mapper.Map(0).size(), seeded);
  odometry::KeyframeFinalEvent final_event;
  final_event.keyframe_id = 1;
  final_event.world_from_cam = TestPose();
  final_event.points = points;
  mapper.Handle(final_event);
  EXPECT_EQ(mapper.Map(0).size(), seeded);
}

TEST(Seeding, AnotherKeyframeSeedsOnlyWhereTheMapIsEmpty) {
  Mapper mapper(SeedEverything(), TestCamera());
  mapper.Handle(Keyframe(1, TestPose(), PlanePoints(4, 1.0f, 3)));
  const int first = mapper.Map(0).size();

  // Same view, points in between the first keyframe's: the fresh Gaussians (opacity 0.1)
  // already cover them.
  const std::vector<odometry::KeyframePoint> between = PlanePoints(4, 3.0f, 4);
  mapper.Handle(Keyframe(2, TestPose(), between));
  const int second = mapper.Map(0).size() - first;
  EXPECT_LE(second, static_cast<int>(between.size()) / 20) << "of " << between.size();

  // Half a view to the side (camera x is the pose's rotated x; the plane is wide): about
  // half of the points lie beyond the mapped part.
  const SE3d shifted = TestPose() * SE3d(SO3d(), Vec3d(0.5 * kWidth / 125.0 * kPlaneDepth, 0, 0));
  const std::vector<odometry::KeyframePoint> side = PlanePoints(4, 1.0f, 5);
  mapper.Handle(Keyframe(3, shifted, side));
  const int third = mapper.Map(0).size() - first - second;
  EXPECT_GT(third, static_cast<int>(side.size()) * 4 / 10);
  EXPECT_LT(third, static_cast<int>(side.size()) * 6 / 10);
  // Each seeded point of keyframe 3 lies in the right half of its image.
  const splat::Gaussians& map = mapper.Map(0);
  const PinholeCamera camera = TestCamera();
  for (int i = first + second; i < map.size(); ++i) {
    const Vec3d p_world(map.position[3 * i], map.position[3 * i + 1], map.position[3 * i + 2]);
    const Vec2d pixel = camera.Project(shifted.Inverse() * p_world);
    EXPECT_GT(pixel.x(), 0.45 * kWidth) << i;
  }
}

// Points of the plane's view pulled to `depth` (a new object in front of it, or the
// plane's own surface seen again).
std::vector<odometry::KeyframePoint> AtDepth(std::vector<odometry::KeyframePoint> points,
                                             double depth) {
  for (odometry::KeyframePoint& p : points) p.idepth = static_cast<float>(1.0 / depth);
  return points;
}

TEST(Seeding, PointsInFrontOfTheMappedSurfaceAreSeededThoughItIsCovered) {
  const std::vector<odometry::KeyframePoint> between = PlanePoints(4, 3.0f, 4);
  for (const double ratio : {0.5, 0.0}) {
    SCOPED_TRACE(ratio);
    MapperOptions options = SeedEverything();
    options.seeding.foreground_ratio = ratio;
    Mapper mapper(options, TestCamera());
    mapper.Handle(Keyframe(1, TestPose(), PlanePoints(4, 1.0f, 3)));
    const int first = mapper.Map(0).size();
    // Nearer than the mapped plane but not by half (depth noise, a relief): covered.
    mapper.Handle(Keyframe(2, TestPose(), AtDepth(between, 0.6 * kPlaneDepth)));
    const int same = mapper.Map(0).size() - first;
    EXPECT_LE(same, static_cast<int>(between.size()) / 20);
    // 0.4 of the depth: an object in front of the plane, which the alpha test alone refuses.
    mapper.Handle(Keyframe(3, TestPose(), AtDepth(between, 0.4 * kPlaneDepth)));
    const int front = mapper.Map(0).size() - first - same;
    if (ratio > 0.0) {
      EXPECT_GT(front, static_cast<int>(between.size()) * 9 / 10);
      EXPECT_EQ(mapper.stats().points_foreground, front);
    } else {
      EXPECT_LE(front, static_cast<int>(between.size()) / 20);
      EXPECT_EQ(mapper.stats().points_foreground, 0);
    }
  }
}

TEST(Seeding, UpdatePassesWaitForEnoughNewPointsAndTheFinalPassTakesTheRest) {
  MapperOptions options;
  options.seeding.min_new_points = 50;
  Mapper mapper(options, TestCamera());
  const std::vector<odometry::KeyframePoint> all = PlanePoints(4, 1.0f, 6);  // 1200
  auto first_n = [&](std::size_t n) {
    return std::vector<odometry::KeyframePoint>(all.begin(),
                                                all.begin() + static_cast<std::ptrdiff_t>(n));
  };
  mapper.Handle(Keyframe(1, TestPose(), first_n(10)));
  EXPECT_EQ(mapper.Map(0).size(), 0);
  odometry::WindowUpdateEvent update;
  update.keyframes.push_back({1, TestPose(), first_n(40), {}});
  mapper.Handle(update);
  EXPECT_EQ(mapper.Map(0).size(), 0);
  EXPECT_EQ(mapper.stats().seeding_skipped, 2);
  update.keyframes[0].points = first_n(60);
  mapper.Handle(update);
  EXPECT_EQ(mapper.Map(0).size(), 60);

  // The final pass seeds the remaining (uncovered: far down the image) points at once.
  odometry::KeyframeFinalEvent final_event;
  final_event.keyframe_id = 1;
  final_event.world_from_cam = TestPose();
  final_event.points = all;
  mapper.Handle(final_event);
  const int after_final = mapper.Map(0).size();
  EXPECT_GT(after_final, 60 + static_cast<int>(all.size()) * 8 / 10);
  EXPECT_LE(after_final, static_cast<int>(all.size()));
  // Nothing follows a final pass.
  update.keyframes[0].points = PlanePoints(4, 2.0f, 7);
  mapper.Handle(update);
  EXPECT_EQ(mapper.Map(0).size(), after_final);
}

TEST(Seeding, LowConfidencePointsAreLeftOut) {
  MapperOptions options = SeedEverything();
  options.seeding.min_idepth_hessian = 50.0;
  Mapper mapper(options, TestCamera());
  std::vector<odometry::KeyframePoint> points = PlanePoints(8, 1.0f, 8);
  for (std::size_t i = 0; i < points.size(); i += 2) points[i].idepth_hessian = 10.0f;
  mapper.Handle(Keyframe(1, TestPose(), points));
  EXPECT_EQ(mapper.Map(0).size(), static_cast<int>(points.size() / 2));
}

}  // namespace
}  // namespace mgso::mapping
