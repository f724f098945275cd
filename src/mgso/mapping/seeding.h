#pragma once
// Seeding: new Gaussians from a keyframe's points, only where the map is still empty (the
// MGSO paper: "we leverage this dense, structured point cloud to initialize 3DGS in
// unmapped areas").
//
// One pass over a keyframe's points:
//   1. valid points: finite positive inverse depth, host pixel inside the image, inverse-
//      depth Hessian at least the option's;
//   2. candidates: valid points whose host pixel was never seeded from this keyframe (and,
//      in an update pass, never considered at all);
//   3. the map's accumulated alpha rendered at the keyframe's current pose, at
//      1/2^render_level resolution (nothing rendered for an empty map: alpha 0);
//   4. a candidate whose pixel has alpha < alpha_threshold becomes a Gaussian at
//      world_from_cam · unproject(u, v, 1/idepth), coloured by the point, scale from its
//      nearest neighbours among all the keyframe's valid points (3DGS create_from_pcd).
// Update passes (window updates) run only once min_new_points candidates have gathered;
// the final pass (marginalization, final depths) considers every point not yet seeded,
// also those an earlier pass found covered.

#include <cstdint>
#include <vector>

#include "mgso/camera/pinhole_camera.h"
#include "mgso/geometry/se3.h"
#include "mgso/mapping/mapper_options.h"
#include "mgso/odometry/odometry_events.h"
#include "mgso/splat/gaussians.h"
#include "mgso/splat/raster_types.h"
#include "mgso/splat/renderer.h"

namespace mgso::mapping {

// Per keyframe and host pixel: considered by a pass, seeded. Full resolution, one byte per
// pixel; released once the keyframe is final (no pass can follow).
class SeedMask {
 public:
  SeedMask() = default;
  SeedMask(int width, int height)
      : flags_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0) {}

  bool considered(int pixel) const { return (Flags(pixel) & kConsidered) != 0; }
  bool seeded(int pixel) const { return (Flags(pixel) & kSeeded) != 0; }
  void MarkConsidered(int pixel) { flags_[static_cast<std::size_t>(pixel)] |= kConsidered; }
  void MarkSeeded(int pixel) { flags_[static_cast<std::size_t>(pixel)] |= kSeeded | kConsidered; }
  void Release() { std::vector<std::uint8_t>().swap(flags_); }
  bool released() const { return flags_.empty(); }

 private:
  static constexpr std::uint8_t kConsidered = 1;
  static constexpr std::uint8_t kSeeded = 2;
  std::uint8_t Flags(int pixel) const { return flags_[static_cast<std::size_t>(pixel)]; }

  std::vector<std::uint8_t> flags_;  // [H·W]
};

enum class SeedPass {
  kUpdate,  // window update: only never-considered points, once enough have gathered
  kFinal,   // marginalization: every point not yet seeded
};

struct SeedPassStats {
  bool ran = false;    // the alpha was rendered and the candidates tested
  int valid = 0;       // valid points of the keyframe
  int candidates = 0;  // valid points the pass could seed
  int seeded = 0;      // Gaussians created
  int covered = 0;     // candidates rejected: alpha ≥ threshold, not in front
  int foreground = 0;  // of the seeded: alpha ≥ threshold, but in front of the map
  double render_ms = 0.0;
  double total_ms = 0.0;
};

struct SeedPassResult {
  splat::Gaussians gaussians;  // the new rows, in the order of the points
  std::vector<float> depths;   // [seeded] camera depth 1/idepth of each (the scene extent)
  SeedPassStats stats;
};

// The point in the world: world_from_cam · unproject(u, v, depth 1/idepth), in double.
Vec3d PointInWorld(const SE3d& world_from_cam, const PinholeCamera& camera,
                   const odometry::KeyframePoint& point);

// Index of the host pixel nearest to (u, v) (clamped into the image): y·W + x.
int HostPixelIndex(const PinholeCamera& camera, float u, float v);

// The alpha of a 1/2^level render at the pixel nearest to full-resolution (u, v).
float AlphaAtPoint(const splat::RenderOutput& render, int level, float u, float v);

// √(mean squared distance to the k nearest other points) of the points[query[i]],
// searched among all `points` (k-d tree): splat::NeighbourScales for a subset, since a
// pass usually seeds a few of many points. Points without a neighbour get `fallback`.
std::vector<float> NeighbourScalesOf(const std::vector<Vec3f>& points,
                                     const std::vector<int>& query, int k, float fallback);

class Seeder {
 public:
  // camera: the keyframes' full-resolution camera.
  Seeder(const SeedingOptions& options, const PinholeCamera& camera);

  bool IsSeedable(const odometry::KeyframePoint& point) const;

  // One pass for the keyframe at world_from_cam with `points`, against `map`; renders with
  // `renderer`. Marks *mask. Returns the new Gaussians (empty if the pass did not run).
  SeedPassResult Seed(const splat::Gaussians& map, const SE3d& world_from_cam,
                      const std::vector<odometry::KeyframePoint>& points, SeedPass pass,
                      SeedMask* mask, splat::Renderer* renderer) const;

  const PinholeCamera& camera() const { return camera_; }
  const SeedingOptions& options() const { return options_; }

 private:
  // The points a pass may seed.
  struct Candidates {
    std::vector<int> valid;       // indices of the valid points
    std::vector<int> candidates;  // indices into `valid`
  };

  Candidates SelectCandidates(const std::vector<odometry::KeyframePoint>& points, SeedPass pass,
                              const SeedMask& mask) const;
  // The candidates whose pixel has alpha below the threshold (alpha null: all), marking
  // the mask; returns indices into `valid`.
  std::vector<int> SelectUncovered(const Candidates& c,
                                   const std::vector<odometry::KeyframePoint>& points,
                                   const splat::RenderOutput* alpha, SeedMask* mask,
                                   SeedPassStats* stats) const;
  // The Gaussians of the seeded points (indices into `valid`, whose entries index
  // `points`); positions[k] is the world position of valid point k.
  splat::Gaussians MakeGaussians(const std::vector<Vec3f>& positions,
                                 const std::vector<int>& seeded,
                                 const std::vector<odometry::KeyframePoint>& points,
                                 const std::vector<int>& valid) const;

  SeedingOptions options_;
  PinholeCamera camera_;
  PinholeCamera render_camera_;  // camera_ at render_level
};

}  // namespace mgso::mapping
