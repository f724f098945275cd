#include "mgso/synth/lighting.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "mgso/synth/random.h"
#include "mgso/synth/scene.h"
#include "mgso/util/options.h"
#include "mgso/util/thread_pool.h"

namespace mgso::synth {
namespace {

// Ray origins are lifted this far off the surface so a ray does not hit its own face.
constexpr double kSurfaceOffsetM = 2e-4;
// A sample whose ambient rays mostly end this close is buried in other geometry (behind a
// poster, under a cabinet, inside a leg): it gets its value from visible neighbours instead,
// so that no dark halo bleeds out around objects standing on or against a face.
constexpr double kBuriedDistanceM = 0.01;
constexpr double kBuriedFraction = 0.7;

float Luminance(const Eigen::Array3f& c) {
  return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
}

// The raw bake of one face: ambient obscurance and direct irradiance per node.
struct FaceBake {
  int primitive = 0;
  int face = 0;
  std::vector<float> ambient;
  std::vector<Eigen::Array3f> direct;
  std::vector<bool> valid;
  double node_area = 0.0;
};

void BakeFace(const Scene& scene, const LightingOptions& options, const Lightmap& map,
              FaceBake& bake) {
  const Primitive& p = scene.primitives()[bake.primitive];
  const int n = map.nu() * map.nv();
  bake.ambient.assign(n, 1.0f);
  bake.direct.assign(n, Eigen::Array3f::Zero());
  bake.valid.assign(n, true);
  const int ao_x = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(options.ao_rays))));
  const int ao_y = std::max(1, (options.ao_rays + ao_x - 1) / ao_x);
  const int light_x =
      std::max(1, static_cast<int>(std::sqrt(static_cast<double>(options.light_samples))));
  const int light_y = std::max(1, (options.light_samples + light_x - 1) / light_x);
  const int surface = Scene::SurfaceId(bake.primitive, bake.face);
  for (int j = 0; j < map.nv(); ++j) {
    for (int i = 0; i < map.nu(); ++i) {
      const int node = j * map.nu() + i;
      // Per-node jitter of the strata, from a hash, so the result does not depend on the
      // order nodes are baked in.
      Rng rng(HashCombine(static_cast<std::uint64_t>(surface), static_cast<std::uint64_t>(node)));
      const Vec3d p_local = LocalPointAt(p, bake.face, map.NodeUv(i, j));
      const SurfacePoint s = LocalSurfacePoint(p, bake.face, p_local);
      const Vec3d normal = p.rotation * s.normal;
      const Vec3d tu = p.rotation * s.tangent_u;
      const Vec3d tv = p.rotation * s.tangent_v;
      const Vec3d origin = p.centre + p.rotation * p_local + kSurfaceOffsetM * normal;

      // Ambient obscurance with cosine-weighted, stratified directions.
      double ambient = 0.0;
      int buried = 0;
      for (int a = 0; a < ao_y; ++a) {
        for (int b = 0; b < ao_x; ++b) {
          const double u1 = (a + rng.Uniform()) / ao_y;
          const double u2 = (b + rng.Uniform()) / ao_x;
          const double r = std::sqrt(u1);
          const double phi = 2.0 * std::numbers::pi * u2;
          const Vec3d dir = r * std::cos(phi) * tu + r * std::sin(phi) * tv +
                            std::sqrt(std::max(0.0, 1.0 - u1)) * normal;
          const auto hit = scene.Intersect({origin, dir}, 1e-7, options.ao_distance_m);
          const double t = hit ? hit->t : options.ao_distance_m;
          if (t < kBuriedDistanceM) ++buried;
          ambient += std::min(1.0, t / options.ao_distance_m);
        }
      }
      const int rays = ao_x * ao_y;
      bake.ambient[node] = static_cast<float>(ambient / rays);
      bake.valid[node] = buried < kBuriedFraction * rays;

      // Area lights with soft shadows.
      Eigen::Array3f direct = Eigen::Array3f::Zero();
      for (const AreaLight& light : scene.lights()) {
        const double area = 4.0 * light.half_u.cross(light.half_v).norm();
        double sum = 0.0;
        for (int a = 0; a < light_y; ++a) {
          for (int b = 0; b < light_x; ++b) {
            const double su = 2.0 * (b + rng.Uniform()) / light_x - 1.0;
            const double sv = 2.0 * (a + rng.Uniform()) / light_y - 1.0;
            const Vec3d target = light.centre + su * light.half_u + sv * light.half_v;
            const Vec3d to = target - origin;
            const double d2 = std::max(to.squaredNorm(), 1e-4);
            const double d = std::sqrt(d2);
            const double cos_surface = normal.dot(to) / d;
            const double cos_light = -light.normal.dot(to) / d;
            if (cos_surface <= 0.0 || cos_light <= 0.0) continue;
            if (scene.Occluded({origin, to}, 1e-7, 1.0 - 1e-6)) continue;
            sum += cos_surface * cos_light / d2;
          }
        }
        direct += light.colour * static_cast<float>(area * sum / (light_x * light_y));
      }
      bake.direct[node] = direct;
    }
  }
}

}  // namespace

void LightingOptions::Validate() const {
  Require(lightmap_spacing_m > 0.0, "lighting.lightmap_spacing_m", "must be positive");
  Require(ao_rays >= 1, "lighting.ao_rays", "must be at least 1");
  Require(light_samples >= 1, "lighting.light_samples", "must be at least 1");
  Require(ao_distance_m > 0.0, "lighting.ao_distance_m", "must be positive");
  Require(ambient_fraction > 0.0 && ambient_fraction <= 1.0, "lighting.ambient_fraction",
          "must be in (0, 1]");
  Require(reference_percentile > 0.0 && reference_percentile < 1.0, "lighting.reference_percentile",
          "must be in (0, 1)");
  Require(reference_irradiance > 0.0, "lighting.reference_irradiance", "must be positive");
}

std::vector<Lightmap> BakeLightmaps(const Scene& scene, const LightingOptions& options,
                                    ThreadPool* pool) {
  options.Validate();
  const auto& primitives = scene.primitives();
  std::vector<Lightmap> maps(primitives.size() * kMaxFaces);
  std::vector<FaceBake> bakes;
  for (int i = 0; i < static_cast<int>(primitives.size()); ++i) {
    for (int f = 0; f < kMaxFaces; ++f) {
      if (!HasFace(primitives[i], f) || primitives[i].faces[f].emissive) continue;
      const FaceExtent extent = FaceSurfaceExtent(primitives[i], f);
      Lightmap& map = maps[Scene::SurfaceId(i, f)];
      map = Lightmap(extent.size, options.lightmap_spacing_m, extent.wraps_u);
      FaceBake bake;
      bake.primitive = i;
      bake.face = f;
      bake.node_area = extent.size.x() * extent.size.y() / (map.nu() * map.nv());
      bakes.push_back(std::move(bake));
    }
  }
  auto bake_range = [&](int begin, int end) {
    for (int b = begin; b < end; ++b) {
      BakeFace(scene, options, maps[Scene::SurfaceId(bakes[b].primitive, bakes[b].face)], bakes[b]);
    }
  };
  if (pool != nullptr) {
    pool->ParallelFor(0, static_cast<int>(bakes.size()), 1, bake_range);
  } else {
    bake_range(0, static_cast<int>(bakes.size()));
  }

  // Balance ambient against direct light (their units are unrelated), then scale to the
  // reference irradiance at the reference percentile of surface area. Sums run in a fixed order.
  double ambient_sum = 0.0;
  double direct_sum = 0.0;
  double weight_sum = 0.0;
  const float ambient_luminance = Luminance(options.ambient_colour);
  for (const FaceBake& bake : bakes) {
    for (std::size_t k = 0; k < bake.ambient.size(); ++k) {
      if (!bake.valid[k]) continue;
      ambient_sum += bake.node_area * static_cast<double>(bake.ambient[k] * ambient_luminance);
      direct_sum += bake.node_area * static_cast<double>(Luminance(bake.direct[k]));
      weight_sum += bake.node_area;
    }
  }
  double ambient_scale = 1.0;
  if (direct_sum > 0.0 && ambient_sum > 0.0 && options.ambient_fraction < 1.0) {
    ambient_scale =
        options.ambient_fraction * direct_sum / ((1.0 - options.ambient_fraction) * ambient_sum);
  }
  const float direct_weight = options.ambient_fraction < 1.0 ? 1.0f : 0.0f;
  std::vector<std::pair<float, double>> luminance;  // (value, area) of valid nodes
  for (FaceBake& bake : bakes) {
    Lightmap& map = maps[Scene::SurfaceId(bake.primitive, bake.face)];
    for (int j = 0; j < map.nv(); ++j) {
      for (int i = 0; i < map.nu(); ++i) {
        const int k = j * map.nu() + i;
        map.at(i, j) =
            static_cast<float>(ambient_scale) * bake.ambient[k] * options.ambient_colour +
            direct_weight * bake.direct[k];
        if (bake.valid[k]) luminance.emplace_back(Luminance(map.at(i, j)), bake.node_area);
      }
    }
  }
  float scale = 1.0f;
  if (!luminance.empty() && weight_sum > 0.0) {
    std::sort(luminance.begin(), luminance.end());
    double acc = 0.0;
    for (const auto& [value, area] : luminance) {
      acc += area;
      if (acc >= options.reference_percentile * weight_sum) {
        if (value > 0.0f) scale = static_cast<float>(options.reference_irradiance) / value;
        break;
      }
    }
  }
  for (FaceBake& bake : bakes) {
    Lightmap& map = maps[Scene::SurfaceId(bake.primitive, bake.face)];
    map.Scale(scale);
    map.FillInvalid(bake.valid);
    map.Smooth();
  }
  return maps;
}

}  // namespace mgso::synth
