#include "mgso/synth/renderer.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/synth/trajectory.h"
#include "mgso/testing/synth_test_util.h"

namespace mgso::synth {
namespace {

using testing::CachedScene;
using testing::LookAt;

constexpr double kRoomHeight = 3.0;

PinholeCamera SmallCamera() { return PinholeCamera{160, 120, 125.0, 125.0, 79.5, 59.5}; }

LightingOptions QuickLighting() {
  LightingOptions lighting;
  lighting.lightmap_spacing_m = 0.5;
  lighting.ao_rays = 1;
  lighting.light_samples = 1;
  return lighting;
}

FaceStyle Glow(float value) {
  FaceStyle style;
  style.tint = Eigen::Array3f::Constant(value);
  style.emissive = true;
  return style;
}

// A 6 × 6 × 3 m room centred at (0, 0, 1.5).
Scene EmptyRoom(const FaceStyle& walls) {
  Scene scene("empty room");
  scene.AddPrimitive(
      MakeShell("room", Vec3d(0, 0, 0.5 * kRoomHeight), Vec3d(6, 6, kRoomHeight), walls));
  return scene;
}

// Depth is z along the optical axis: on the wall x = 3 it is (3 − o_x) / d_x for the ray
// d = R K⁻¹ (u, v, 1), whatever the camera's orientation.
TEST(Renderer, DepthOfAPlaneIsExact) {
  Scene scene = EmptyRoom(Glow(0.5f));
  scene.Finalize(QuickLighting());
  const PinholeCamera camera = SmallCamera();
  const Renderer renderer(scene, camera, {}, 1);
  const Vec3d eye(0.3, -0.2, 1.4);
  const SE3d facing = LookAt(eye, eye + Vec3d::UnitX());
  const SE3d tilted(SO3d::FromMatrix(WorldFromCamRotation(0.35, -0.2, 0.1)), eye);
  for (const SE3d& pose : {facing, tilted}) {
    const ImageF depth = renderer.RenderDepth(pose);
    int checked = 0;
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u) {
        const auto hit = renderer.CastPixel(pose, u, v);
        ASSERT_TRUE(hit);
        if (hit->face != 1) continue;  // the +x wall
        const Vec3d d = pose.rotation_matrix() * camera.Unproject(Vec2d(u, v));
        const double expected = (3.0 - eye.x()) / d.x();
        EXPECT_NEAR(depth(u, v), expected, 2e-6 * expected) << u << " " << v;
        ++checked;
      }
    }
    EXPECT_GT(checked, camera.width * camera.height / 3);
  }
  // Facing the wall, every pixel on it has the same depth.
  const ImageF depth = renderer.RenderDepth(facing);
  EXPECT_FLOAT_EQ(depth(80, 60), 2.7f);
  EXPECT_FLOAT_EQ(depth(3, 4), 2.7f);
}

// A bright box whose left edge projects exactly onto pixel column 40 and whose top edge onto
// row 30: with pixel centres at integer coordinates those pixels are half covered.
TEST(Renderer, PixelCentresAreAtIntegerCoordinates) {
  const PinholeCamera camera = SmallCamera();
  const double front = 1.9;  // distance of the box's front face
  // Camera at (0, 0, 1.5) looking along +x: image right is world −y, image down is −z.
  const double y_edge = -(40.0 - camera.cx) * front / camera.fx;
  const double z_top = 1.5 - (30.0 - camera.cy) * front / camera.fy;
  Scene scene = EmptyRoom(Glow(0.2f));
  scene.AddPrimitive(MakeBox("box", Vec3d(front + 0.1, y_edge - 0.5, z_top - 0.4),
                             Vec3d(0.2, 1.0, 0.8), 0.0, Glow(0.8f)));
  scene.Finalize(QuickLighting());
  RenderOptions options;
  options.supersampling = 4;   // samples at ±1/8 and ±3/8: an edge through the centre splits them
  options.psf_sigma_px = 0.0;  // the sampling alone
  const Renderer renderer(scene, camera, options, 1);
  const RadianceFrame frame = renderer.RenderRadiance(LookAt(Vec3d(0, 0, 1.5), Vec3d(1, 0, 1.5)));
  const int row = 45;     // inside the box's rows
  const int column = 60;  // inside its columns
  EXPECT_NEAR(frame.radiance(39, row, 0), 0.2f, 1e-6);
  EXPECT_NEAR(frame.radiance(40, row, 0), 0.5f, 1e-6);
  EXPECT_NEAR(frame.radiance(41, row, 0), 0.8f, 1e-6);
  EXPECT_NEAR(frame.radiance(column, 29, 0), 0.2f, 1e-6);
  EXPECT_NEAR(frame.radiance(column, 30, 0), 0.5f, 1e-6);
  EXPECT_NEAR(frame.radiance(column, 31, 0), 0.8f, 1e-6);
  EXPECT_NEAR(frame.radiance(40, 30, 0), 0.2f + 0.6f * 0.25f, 1e-6);  // a quarter covered

  // The lens PSF blurs the edge symmetrically about the same pixel centre: the edge pixel
  // keeps the mean, its neighbours move towards it by the same amount, far pixels keep
  // their values.
  options.psf_sigma_px = 0.6;
  const Renderer soft_renderer(scene, camera, options, 1);
  const RadianceFrame soft =
      soft_renderer.RenderRadiance(LookAt(Vec3d(0, 0, 1.5), Vec3d(1, 0, 1.5)));
  EXPECT_NEAR(soft.radiance(40, row, 0), 0.5f, 1e-5);
  EXPECT_GT(soft.radiance(39, row, 0), 0.2f + 0.01f);
  EXPECT_NEAR(soft.radiance(39, row, 0) - 0.2f, 0.8f - soft.radiance(41, row, 0), 1e-5);
  EXPECT_NEAR(soft.radiance(30, row, 0), 0.2f, 1e-5);
  EXPECT_NEAR(soft.radiance(50, row, 0), 0.8f, 1e-5);
}

double Bilinear(const ImageRgb8& image, double x, double y, int c) {
  const int x0 = static_cast<int>(std::floor(x));
  const int y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0;
  const double fy = y - y0;
  auto at = [&](int xx, int yy) { return static_cast<double>(image(xx, yy, c)); };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

// Smooth depth around a pixel (no occlusion boundary within a pixel).
bool SmoothDepth(const ImageF& depth, int x, int y) {
  const float d = depth(x, y);
  if (!(d > 0.0f)) return false;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      if (std::abs(depth(x + dx, y + dy) - d) > 0.02f * d) return false;
    }
  }
  return true;
}

struct ReprojectionErrors {
  double median = 0.0;
  double within_4_levels = 0.0;  // fraction of samples with mean |ΔRGB| <= 4
  int samples = 0;
};

// Back-projects random pixels of frame A with their depth, moves them by `b_from_a`, and
// compares their colour with frame B's where they are visible in B.
ReprojectionErrors Reproject(const RenderedFrame& a, const RenderedFrame& b, const SE3d& b_from_a,
                             const PinholeCamera& camera) {
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> ux(2, camera.width - 3);
  std::uniform_int_distribution<int> uy(2, camera.height - 3);
  std::vector<double> errors;
  for (int trial = 0; trial < 20000 && errors.size() < 3000; ++trial) {
    const int x = ux(rng);
    const int y = uy(rng);
    if (!SmoothDepth(a.depth, x, y)) continue;
    const Vec3d p_b = b_from_a * camera.Unproject(Vec2d(x, y), a.depth(x, y));
    if (p_b.z() <= 0.1) continue;
    const Vec2d q = camera.Project(p_b);
    if (!camera.InImage(q, 2.0)) continue;
    const int qx = static_cast<int>(std::lround(q.x()));
    const int qy = static_cast<int>(std::lround(q.y()));
    // Visible in B: B's depth there is the point's depth (not something in front of it).
    if (!SmoothDepth(b.depth, qx, qy) ||
        std::abs(static_cast<double>(b.depth(qx, qy)) - p_b.z()) > 0.03 * p_b.z()) {
      continue;
    }
    double error = 0.0;
    for (int c = 0; c < 3; ++c)
      error += std::abs(Bilinear(b.rgb, q.x(), q.y(), c) - a.rgb(x, y, c));
    errors.push_back(error / 3.0);
  }
  ReprojectionErrors result;
  result.samples = static_cast<int>(errors.size());
  if (errors.empty()) return result;
  std::sort(errors.begin(), errors.end());
  result.median = errors[errors.size() / 2];
  result.within_4_levels =
      static_cast<double>(std::upper_bound(errors.begin(), errors.end(), 4.0) - errors.begin()) /
      errors.size();
  return result;
}

// The rendered colours, depths and poses agree: a point seen in one frame has the same
// colour where the ground truth puts it in another (brightness constancy and exact
// geometry), and the test is sharp enough to reject a wrong pose.
TEST(Renderer, GroundTruthReprojectsColours) {
  const Scene& scene = CachedScene("room");
  const PinholeCamera camera = SmallCamera();
  const Renderer renderer(scene, camera, {}, 2);
  const LoopTrajectory trajectory = MakeLoopTrajectory(scene, {}, 10.0, 3);
  const SE3d world_from_a = trajectory.WorldFromCam(1.0);
  const SE3d world_from_b = trajectory.WorldFromCam(1.4);
  const RenderedFrame a = renderer.Render(world_from_a);
  const RenderedFrame b = renderer.Render(world_from_b);
  const SE3d b_from_a = world_from_b.Inverse() * world_from_a;

  const ReprojectionErrors right = Reproject(a, b, b_from_a, camera);
  ASSERT_GT(right.samples, 1000);
  EXPECT_LT(right.median, 1.5);
  EXPECT_GT(right.within_4_levels, 0.85);
  RecordProperty("median_error_levels", std::to_string(right.median));

  // The same test with the pose inverted, or with its rotation transposed, must fail.
  const SE3d inverted = b_from_a.Inverse();
  const SE3d transposed(b_from_a.rotation().Inverse(), b_from_a.translation());
  for (const SE3d& wrong : {inverted, transposed}) {
    const ReprojectionErrors e = Reproject(a, b, wrong, camera);
    if (e.samples < 100) continue;  // most points left the image or are occluded: also a fail
    EXPECT_GT(e.median, 4.0 * right.median + 3.0) << "right pose: " << right.median;
    EXPECT_LT(e.within_4_levels, 0.6) << "right pose: " << right.within_4_levels;
  }
}

TEST(Renderer, AdaptiveSamplingMatchesTracingEverySample) {
  const Scene& scene = CachedScene("office");
  const PinholeCamera camera = SmallCamera();
  RenderOptions full;
  full.adaptive = false;
  const Renderer adaptive_renderer(scene, camera, {}, 2);
  const Renderer full_renderer(scene, camera, full, 2);
  const SE3d pose = MakeLoopTrajectory(scene, {}, 10.0, 1).WorldFromCam(2.0);
  const ImageRgbF a = adaptive_renderer.RenderRadiance(pose).radiance;
  const ImageRgbF b = full_renderer.RenderRadiance(pose).radiance;
  double sum = 0.0;
  int large = 0;
  for (std::size_t i = 0; i < a.num_values(); ++i) {
    const double d = std::abs(static_cast<double>(a.data()[i]) - static_cast<double>(b.data()[i]));
    sum += d;
    if (d > 2.0 / 255.0) ++large;
  }
  EXPECT_LT(sum / a.num_values(), 0.2 / 255.0);
  // Differences come from objects thinner than the pixel spacing (chair legs at this small
  // size), which the neighbourhood test cannot see between centre rays.
  EXPECT_LT(large, static_cast<int>(a.num_values() / 250));
}

TEST(Renderer, OutputDoesNotDependOnThreads) {
  const Scene& scene = CachedScene("room");
  const PinholeCamera camera = SmallCamera();
  const SE3d pose = MakeLoopTrajectory(scene, {}, 10.0, 2).WorldFromCam(0.5);
  const RenderedFrame one = Renderer(scene, camera, {}, 1).Render(pose);
  const RenderedFrame two = Renderer(scene, camera, {}, 2).Render(pose);
  EXPECT_TRUE(std::equal(one.rgb.data(), one.rgb.data() + one.rgb.num_values(), two.rgb.data()));
  EXPECT_TRUE(
      std::equal(one.depth.data(), one.depth.data() + one.depth.num_values(), two.depth.data()));
}

// Fraction of pixels whose grey-level gradient is below `threshold` (levels per pixel).
double FlatFraction(const ImageRgb8& rgb, double threshold) {
  int flat = 0;
  int total = 0;
  auto grey = [&](int x, int y) {
    return (static_cast<double>(rgb(x, y, 0)) + rgb(x, y, 1) + rgb(x, y, 2)) / 3.0;
  };
  for (int y = 1; y + 1 < rgb.height(); ++y) {
    for (int x = 1; x + 1 < rgb.width(); ++x) {
      const double gx = 0.5 * (grey(x + 1, y) - grey(x - 1, y));
      const double gy = 0.5 * (grey(x, y + 1) - grey(x, y - 1));
      if (std::hypot(gx, gy) < threshold) ++flat;
      ++total;
    }
  }
  return static_cast<double>(flat) / total;
}

// The office is made of large flat regions (the paper's case for interpolating depth where
// direct odometry selects no pixels); the room is textured almost everywhere.
TEST(Renderer, OfficeHasLargeLowTextureRegions) {
  const PinholeCamera camera{320, 240, 250.0, 250.0, 159.5, 119.5};
  auto mean_flat_fraction = [&](const char* name) {
    const Scene& scene = CachedScene(name);
    const Renderer renderer(scene, camera, {}, 2);
    const LoopTrajectory trajectory = MakeLoopTrajectory(scene, {}, 10.0, 4);
    double sum = 0.0;
    for (int k = 0; k < 4; ++k) {
      sum += FlatFraction(renderer.Render(trajectory.WorldFromCam(2.5 * k)).rgb, 1.5);
    }
    return sum / 4;
  };
  const double office = mean_flat_fraction("office");
  const double room = mean_flat_fraction("room");
  EXPECT_GT(office, 0.33);
  EXPECT_GT(office, room + 0.08);
  EXPECT_LT(room, 0.33);
}

}  // namespace
}  // namespace mgso::synth
