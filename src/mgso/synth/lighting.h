#pragma once
// Static, view-independent lighting, baked into per-face lightmaps: ambient light weighted
// by ambient occlusion (corners, contact regions and the undersides of furniture darken), and
// rectangular area lights (ceiling panels) with soft shadows. Everything is Lambertian: the
// brightness of a surface point is the same from every viewpoint, no highlight or shadow
// moves with the camera.

#include <vector>

#include <Eigen/Core>

#include "mgso/geometry/types.h"
#include "mgso/synth/lightmap.h"

namespace mgso {
class ThreadPool;
}  // namespace mgso

namespace mgso::synth {

class Scene;

// A Lambertian emitter: the rectangle centre ± half_u ± half_v, emitting towards `normal`.
struct AreaLight {
  Vec3d centre = Vec3d::Zero();
  Vec3d half_u = Vec3d::UnitX();
  Vec3d half_v = Vec3d::UnitY();
  Vec3d normal = -Vec3d::UnitZ();
  Eigen::Array3f colour = Eigen::Array3f::Ones();  // relative colour and strength
};

struct LightingOptions {
  double lightmap_spacing_m = 0.05;  // distance between baked samples
  int ao_rays = 32;                  // ambient-occlusion rays per sample
  int light_samples = 16;            // shadow rays per area light per sample
  // Occluders farther than this do not darken the ambient term (obscurance rather than
  // occlusion: in a closed room every ray hits something).
  double ao_distance_m = 0.6;
  // Share of the ambient term in the mean irradiance (the rest comes from the lights).
  double ambient_fraction = 0.5;
  // Normalization: this fraction of the surface area (the darker part) receives at most
  // `reference_irradiance`, so that a white surface there renders at that fraction of full
  // scale and only the brightest remainder can clip. A high percentile, because undersides,
  // backs and corners that the camera rarely sees would drag a median down.
  double reference_percentile = 0.9;
  double reference_irradiance = 1.0;
  Eigen::Array3f ambient_colour = Eigen::Array3f(0.96f, 0.98f, 1.04f);

  template <typename V>
  void VisitFields(V&& v) {
    v("lightmap_spacing_m", lightmap_spacing_m);
    v("ao_rays", ao_rays);
    v("light_samples", light_samples);
    v("ao_distance_m", ao_distance_m);
    v("ambient_fraction", ambient_fraction);
    v("reference_percentile", reference_percentile);
    v("reference_irradiance", reference_irradiance);
  }
  void Validate() const;
};

// One lightmap per (primitive, face) (index primitive · kMaxFaces + face); emissive and
// absent faces get an empty one. `scene` must have its acceleration structure built.
std::vector<Lightmap> BakeLightmaps(const Scene& scene, const LightingOptions& options,
                                    ThreadPool* pool);

}  // namespace mgso::synth
