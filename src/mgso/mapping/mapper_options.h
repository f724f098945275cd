#pragma once
// Options of the online Gaussian mapper (config key "mapping"). Defaults follow the MGSO
// paper (3DGS's optimization defaults, densification every 1000 iterations with AbsGS's
// split rule, opacity pruning) and Photo-SLAM (Gaussian-pyramid training, times-of-use
// keyframe sampling); where this mapper chooses for itself, docs/mapping.md says why.

#include <cstdint>
#include <string>
#include <vector>

#include "mgso/splat/initialization.h"
#include "mgso/splat/trainer.h"

namespace mgso::mapping {

// The initialization of seeded Gaussians: 3DGS's, with opacity 0.5 (see SeedingOptions).
inline splat::InitializationOptions SeedInitialization() {
  splat::InitializationOptions options;
  options.initial_opacity = 0.5f;
  return options;
}

// Where and how a keyframe's points become Gaussians (docs/mapping.md, "Seeding").
struct SeedingOptions {
  // A point becomes a Gaussian only where the map's accumulated alpha, rendered at its
  // keyframe's current pose, is below this: the map is empty there (the MGSO idea: insert
  // Gaussians in unmapped areas only). A trained surface gives about 1, as do freshly
  // seeded Gaussians (opacity 0.5, overlapping their neighbours) on a uniform point grid;
  // less where the points are sparse (docs/mapping.md measures the choice).
  double alpha_threshold = 0.3;
  // The alpha is rendered at 1/2^render_level of the keyframe's resolution (cheap: 1/16
  // of the pixels at level 2).
  int render_level = 2;
  // A point on a pixel whose alpha is reached is still seeded when it lies in front of the
  // mapped surface there: its depth below foreground_ratio × the map's rendered depth
  // (Σ α T z / α). A new object in front of mapped background then gets Gaussians, which
  // the alpha test alone would refuse it. 0: the alpha test only. At 0.8 the static room
  // seeded 14 % more Gaussians for 0.35 dB less; at 0.5 it is neutral (docs/mapping.md).
  double foreground_ratio = 0.5;
  // A window update runs a keyframe's seeding pass only once it holds at least this many
  // points never considered before (DSO activates points into a window keyframe a few at a
  // time). The final pass (marginalization) always runs.
  int min_new_points = 200;
  // Points with a lower inverse-depth Hessian (idepth_hessian) are not seeded; 0 keeps all
  // (MGSO seeds from every point the odometry outputs, interpolated ones included).
  double min_idepth_hessian = 0.0;
  // The initial scale of a Gaussian is at most this many pixels of its keyframe
  // (σ ≤ max_pixel_scale · depth / f; 0: no cap). 3DGS's neighbour scale gives an isolated
  // point (a stray depth, a few points through a window) a scale of the distance to the
  // next ones: a blob of decimetres that covers whole views in the seeding test (so that
  // their keyframes seed nothing) and that an online schedule never trains or prunes away.
  // Measured on the default sequence: docs/mapping.md.
  double max_pixel_scale = 10.0;
  // The new Gaussians: 3DGS's create_from_pcd (identity rotation, isotropic scale
  // √(mean squared distance to the 3 nearest points), searched among all of the keyframe's
  // valid points), RGB colour (sh_degree 0, the MGSO paper's choice), but opacity 0.5, not
  // 3DGS's 0.1: 3DGS trains each Gaussian thousands of times, an online CPU mapper a few
  // dozen, and Adam raises an opacity logit by at most ~opacity_lr a step. Seeded at 0.1 the
  // map renders at 12.7 dB before training (the background shows through), at 0.5 21.5 dB;
  // in real time it is what most of the map gets (docs/mapping.md, "Seeding").
  splat::InitializationOptions gaussians = SeedInitialization();

  template <class V>
  void VisitFields(V&& v) {
    v("alpha_threshold", alpha_threshold);
    v("render_level", render_level);
    v("foreground_ratio", foreground_ratio);
    v("min_new_points", min_new_points);
    v("min_idepth_hessian", min_idepth_hessian);
    v("max_pixel_scale", max_pixel_scale);
    v("gaussians", gaussians);
  }
};

// Photo-SLAM's Gaussian-pyramid training (its GausPyramid.num_sub_levels = 2,
// sub_level_times_of_use = [8, 8]; here one sub-level: see below).
struct PyramidOptions {
  // Uses of each keyframe at its coarse levels, coarsest first: with [8, 8] its first 8
  // uses are at 1/4 resolution, the next 8 at 1/2, all later ones at full resolution. The
  // length is the number of sub-levels (0 to 4; empty: always full resolution). The default
  // [8] (8 uses at 1/2, then full resolution): in a real-time CPU stream, where most
  // keyframes get about a dozen uses, Photo-SLAM's 1/4 level cost the map about 1 dB
  // (docs/mapping.md, "Pyramid schedule").
  std::vector<int> sub_level_uses = {8};

  template <class V>
  void VisitFields(V&& v) {
    v("sub_level_uses", sub_level_uses);
  }
  int num_sub_levels() const { return static_cast<int>(sub_level_uses.size()); }
};

// Photo-SLAM's times-of-use keyframe sampling (useOneRandomSlidingWindowKeyframe).
struct SamplingOptions {
  // Uses a new keyframe is credited with; keyframes with credit left are drawn first, so
  // new keyframes are trained more. Photo-SLAM: 2 (TUM monocular), 8 (Replica, with a GPU's
  // iteration rate); a CPU trains fewer iterations per keyframe, so 2.
  int new_keyframe_uses = 2;
  // When no keyframe has credit left: "uniform" gives every keyframe one more use
  // (Photo-SLAM), "loss" draws one with probability ∝ its last training loss.
  std::string refill = "uniform";

  template <class V>
  void VisitFields(V&& v) {
    v("new_keyframe_uses", new_keyframe_uses);
    v("refill", refill);
  }
};

// 3DGS's cameras_extent E, which scales the position learning rate and the densification
// size thresholds, fixed when a segment starts training:
//   E = max(camera_factor · max_i ‖c_i − c̄‖, depth_factor · median seeded depth).
// The depth term keeps E meaningful while the keyframe centres are still close together
// (a monocular segment starts with a tiny baseline).
struct ExtentOptions {
  double camera_factor = 1.1;  // 3DGS getNerfppNorm
  double depth_factor = 1.0;

  template <class V>
  void VisitFields(V&& v) {
    v("camera_factor", camera_factor);
    v("depth_factor", depth_factor);
  }
};

// The splat trainer's options with the mapper's defaults: AbsGS densification and pruning
// every 1000 iterations for the whole run, no opacity reset (it would erase the trained
// map of every region the camera has left), opacity pruning only (no screen-size or
// world-size pruning).
splat::TrainerOptions DefaultMapperTrainerOptions();

struct MapperOptions {
  // Of the keyframe order (sampling) and of the densification's split samples.
  std::uint64_t seed = 0;
  SeedingOptions seeding;
  PyramidOptions pyramid;
  SamplingOptions sampling;
  ExtentOptions extent;
  splat::TrainerOptions trainer = DefaultMapperTrainerOptions();
  // Exposure compensation. The map holds the colours of its segment's first keyframe's
  // exposure; every keyframe's training target and seed colours are related to them by a
  // gain and offset, so that a camera's auto exposure does not blur the map:
  //  - "times": the ratio of the frames' exposure times (DSO's times.txt), no offset;
  //  - "affine": the odometry's photometric state, gain t·e^a relative to the reference's
  //    and offset from b (DSO's brightness model, for cameras that record no exposure);
  //  - "auto" (default): "times" where both frames have exposure times, else "off" (the
  //    odometry's free a and b drift on a constant exposure and cost up to 1.3 dB there:
  //    choose "affine" for a camera with auto exposure that records no exposure times);
  //  - "off": every image taken as it is.
  // Measured in docs/mapping.md ("Exposure").
  std::string exposure = "auto";
  // Every Gaussian is anchored to the keyframe that seeded it (clones and split children
  // inherit it): when the window optimization or marginalization moves that keyframe, its
  // Gaussians move with it by the same rigid motion (new · old⁻¹), so the map keeps up
  // with the refined poses instead of training towards them. false: only the training
  // views move.
  bool anchor_gaussians = true;

  template <class V>
  void VisitFields(V&& v) {
    v("seed", seed);
    v("exposure", exposure);
    v("anchor_gaussians", anchor_gaussians);
    v("seeding", seeding);
    v("pyramid", pyramid);
    v("sampling", sampling);
    v("extent", extent);
    v("trainer", trainer);
  }
  // Throws InputError naming the option "mapping.<field>" (nested splat options too, e.g.
  // "mapping.trainer.adam.eps").
  void Validate() const;
};

// MapperOptions::exposure as a value; InputError naming "mapping.exposure" for any other text.
enum class ExposureMode { kAuto, kTimes, kAffine, kOff };
ExposureMode ParseExposureMode(const std::string& text);

}  // namespace mgso::mapping
