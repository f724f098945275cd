#include "mgso/mapping/seeding.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "mgso/splat/initialization.h"
#include "mgso/splat/view.h"
#include "mgso/util/timer.h"

namespace mgso::mapping {
namespace {

int NearestIndex(float coordinate, int size) {
  return std::clamp(static_cast<int>(std::lround(coordinate)), 0, size - 1);
}

}  // namespace

Vec3d PointInWorld(const SE3d& world_from_cam, const PinholeCamera& camera,
                   const odometry::KeyframePoint& point) {
  const double depth = 1.0 / static_cast<double>(point.idepth);
  return world_from_cam * camera.Unproject(Vec2d(point.u, point.v), depth);
}

int HostPixelIndex(const PinholeCamera& camera, float u, float v) {
  return NearestIndex(v, camera.height) * camera.width + NearestIndex(u, camera.width);
}

// The render's pixel nearest the level-0 host pixel (u, v).
std::size_t RenderPixel(const splat::RenderOutput& render, int level, float u, float v) {
  // Level-l pixel x has its centre at level-0 coordinate (x + 0.5)·2^l − 0.5 (pyramid.h).
  const float scale = std::ldexp(1.0f, -level);
  const int x = NearestIndex((u + 0.5f) * scale - 0.5f, render.width);
  const int y = NearestIndex((v + 0.5f) * scale - 0.5f, render.height);
  return static_cast<std::size_t>(y) * static_cast<std::size_t>(render.width) +
         static_cast<std::size_t>(x);
}

float AlphaAtPoint(const splat::RenderOutput& render, int level, float u, float v) {
  return render.alpha[RenderPixel(render, level, u, v)];
}

Seeder::Seeder(const SeedingOptions& options, const PinholeCamera& camera)
    : options_(options),
      camera_(camera),
      render_camera_(camera.AtPyramidLevel(options.render_level)) {}

bool Seeder::IsSeedable(const odometry::KeyframePoint& point) const {
  return std::isfinite(point.idepth) && point.idepth > 0.0f && std::isfinite(point.u) &&
         std::isfinite(point.v) && camera_.InImage(Vec2d(point.u, point.v)) &&
         std::isfinite(1.0 / static_cast<double>(point.idepth)) &&
         !(static_cast<double>(point.idepth_hessian) < options_.min_idepth_hessian);
}

splat::Gaussians Seeder::MakeGaussians(const std::vector<Vec3f>& positions,
                                       const std::vector<int>& seeded,
                                       const std::vector<odometry::KeyframePoint>& points,
                                       const std::vector<int>& valid) const {
  // 3DGS create_from_pcd: isotropic log-scale from the neighbours (among every valid point
  // of the keyframe, so that it reflects the keyframe's point density, not only that of the
  // few points seeded now), identity rotation, the initial opacity, f_dc = (rgb − 0.5)/C0.
  const splat::InitializationOptions& init = options_.gaussians;
  const std::vector<float> scales =
      splat::NeighbourScales(positions, init.neighbours, init.min_scale, &seeded);
  const int n = static_cast<int>(seeded.size());
  splat::Gaussians g = splat::Gaussians::Zeros(n, init.sh_degree);
  const float opacity_logit = std::log(init.initial_opacity / (1.0f - init.initial_opacity));
  for (int r = 0; r < n; ++r) {
    const auto row = static_cast<std::size_t>(r);
    const int k = seeded[row];
    const odometry::KeyframePoint& p = points[static_cast<std::size_t>(valid[k])];
    float s = std::max(scales[row], init.min_scale);
    if (init.max_scale > 0.0f) s = std::min(s, init.max_scale);
    if (options_.max_pixel_scale > 0.0) {
      // σ of max_pixel_scale pixels at the point's depth in its keyframe.
      const double depth = 1.0 / static_cast<double>(p.idepth);
      s = std::min(s, static_cast<float>(options_.max_pixel_scale * depth / camera_.fx));
    }
    for (std::size_t d = 0; d < 3; ++d) {
      g.position[3 * row + d] =
          positions[static_cast<std::size_t>(k)][static_cast<Eigen::Index>(d)];
      g.log_scale[3 * row + d] = std::log(s);
      g.color[3 * row + d] = (std::clamp(p.rgb[d], 0.0f, 1.0f) - 0.5f) / splat::kShC0;
    }
    g.rotation[4 * row] = 1.0f;
    g.opacity_logit[row] = opacity_logit;
  }
  return g;
}

Seeder::Candidates Seeder::SelectCandidates(const std::vector<odometry::KeyframePoint>& points,
                                            SeedPass pass, const SeedMask& mask) const {
  Candidates c;
  c.valid.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const odometry::KeyframePoint& p = points[i];
    if (!IsSeedable(p)) continue;
    c.valid.push_back(static_cast<int>(i));
    const int pixel = HostPixelIndex(camera_, p.u, p.v);
    if (mask.seeded(pixel)) continue;
    if (pass == SeedPass::kUpdate && mask.considered(pixel)) continue;
    c.candidates.push_back(static_cast<int>(c.valid.size()) - 1);
  }
  return c;
}

std::vector<int> Seeder::SelectUncovered(const Candidates& c,
                                         const std::vector<odometry::KeyframePoint>& points,
                                         const splat::RenderOutput* alpha, SeedMask* mask,
                                         SeedPassStats* stats) const {
  std::vector<int> seeded;
  for (const int k : c.candidates) {
    const odometry::KeyframePoint& p = points[static_cast<std::size_t>(c.valid[k])];
    const int pixel = HostPixelIndex(camera_, p.u, p.v);
    if (mask->seeded(pixel)) continue;  // two points on one pixel: the first one counts
    bool uncovered = alpha == nullptr;
    if (!uncovered) {
      const std::size_t at = RenderPixel(*alpha, options_.render_level, p.u, p.v);
      const double a = alpha->alpha[at];
      uncovered = a < options_.alpha_threshold;
      // Covered, but in front of the surface the map shows there: a new object.
      if (!uncovered && !alpha->depth.empty() &&
          1.0 / static_cast<double>(p.idepth) <
              options_.foreground_ratio * static_cast<double>(alpha->depth[at]) / a) {
        uncovered = true;
        ++stats->foreground;
      }
    }
    if (uncovered) {
      seeded.push_back(k);
      mask->MarkSeeded(pixel);
    } else {
      mask->MarkConsidered(pixel);
      ++stats->covered;
    }
  }
  stats->seeded = static_cast<int>(seeded.size());
  return seeded;
}

SeedPassResult Seeder::Seed(const splat::Gaussians& map, const SE3d& world_from_cam,
                            const std::vector<odometry::KeyframePoint>& points, SeedPass pass,
                            SeedMask* mask, splat::Renderer* renderer) const {
  Stopwatch watch;
  SeedPassResult result;
  SeedPassStats& stats = result.stats;
  const Candidates c = SelectCandidates(points, pass, *mask);
  stats.valid = static_cast<int>(c.valid.size());
  stats.candidates = static_cast<int>(c.candidates.size());
  const bool enough = pass == SeedPass::kFinal ? !c.candidates.empty()
                                               : stats.candidates >= options_.min_new_points;
  if (!enough) return result;
  stats.ran = true;

  // The map as this keyframe sees it now. An empty map covers nothing.
  const splat::RenderOutput* alpha = nullptr;
  if (!map.empty()) {
    Stopwatch render_watch;
    alpha = &renderer->Render(map, splat::View{render_camera_, world_from_cam.Inverse()});
    stats.render_ms = render_watch.ElapsedMs();
  }
  const std::vector<int> seeded = SelectUncovered(c, points, alpha, mask, &stats);

  if (!seeded.empty()) {
    std::vector<Vec3f> positions;  // [valid] world positions of all valid points
    positions.reserve(c.valid.size());
    for (const int i : c.valid) {
      positions.push_back(
          PointInWorld(world_from_cam, camera_, points[static_cast<std::size_t>(i)]).cast<float>());
    }
    result.gaussians = MakeGaussians(positions, seeded, points, c.valid);
    result.depths.reserve(seeded.size());
    for (const int k : seeded) {
      result.depths.push_back(1.0f / points[static_cast<std::size_t>(c.valid[k])].idepth);
    }
  }
  stats.total_ms = watch.ElapsedMs();
  return result;
}

}  // namespace mgso::mapping
