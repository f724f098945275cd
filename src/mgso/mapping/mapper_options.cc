#include "mgso/mapping/mapper_options.h"

#include <cmath>
#include <string>
#include <string_view>
#include <utility>

#include "mgso/util/error.h"
#include "mgso/util/options.h"

namespace mgso::mapping {
namespace {

constexpr int kMaxSubLevels = 4;  // 1/16 of 640×480 is 40×30: coarser teaches nothing

bool FiniteNonNegative(double x) { return std::isfinite(x) && x >= 0.0; }

void ValidateSeeding(const SeedingOptions& seeding) {
  Require(seeding.alpha_threshold > 0.0 && seeding.alpha_threshold <= 1.0,
          "mapping.seeding.alpha_threshold", "must be in (0, 1]");
  Require(seeding.render_level >= 0 && seeding.render_level <= kMaxSubLevels,
          "mapping.seeding.render_level", "must be in [0, 4]");
  Require(seeding.foreground_ratio >= 0.0 && seeding.foreground_ratio < 1.0,
          "mapping.seeding.foreground_ratio", "must be in [0, 1)");
  Require(seeding.min_new_points >= 1, "mapping.seeding.min_new_points", "must be at least 1");
  Require(FiniteNonNegative(seeding.min_idepth_hessian), "mapping.seeding.min_idepth_hessian",
          "must be finite and non-negative");
  Require(FiniteNonNegative(seeding.max_pixel_scale), "mapping.seeding.max_pixel_scale",
          "must be finite and non-negative");
  seeding.gaussians.Validate("mapping.seeding.gaussians.");
}

void ValidatePyramid(const PyramidOptions& pyramid) {
  Require(pyramid.num_sub_levels() <= kMaxSubLevels, "mapping.pyramid.sub_level_uses",
          "must have at most 4 entries (sub-levels)");
  for (const int uses : pyramid.sub_level_uses) {
    Require(uses >= 0, "mapping.pyramid.sub_level_uses", "must be non-negative");
  }
}

}  // namespace

splat::TrainerOptions DefaultMapperTrainerOptions() {
  splat::TrainerOptions options;
  splat::DensificationOptions& densification = options.densification;
  densification.strategy = "absgs";  // MGSO: AbsGS's homodirectional split against floaters
  densification.interval = 1000;     // MGSO: "every 1000 training iterations"
  densification.start_iteration = 0;
  densification.stop_iteration = 1'000'000'000;  // online: new keyframes keep coming
  densification.opacity_reset_interval = 0;      // as Photo-SLAM's monocular configs
  densification.max_screen_radius = 0.0;         // the paper prunes by opacity only
  densification.max_world_size = 0.0;
  // Learning rates for the few dozen uses a keyframe gets from a CPU mapper (3DGS's are
  // tuned for 30k iterations on a GPU): colour and log-scale × 4, position × 2; opacity and
  // rotation as 3DGS. Deterministic, default sequence, ~300 iterations in the stream:
  // 27.7 → 28.5 dB, and 35.0 → 35.2 dB after 1000 more (docs/mapping.md, "Training").
  splat::AdamOptions& adam = options.adam;
  adam.color_lr = 4.0 * 0.0025;
  adam.log_scale_lr = 4.0 * 0.005;
  adam.position_lr_init = 2.0 * 0.00016;
  // The mapping thread keeps to one core: on a 2-core machine the tracking thread has the
  // other, and real-time tracking comes first (docs/system.md).
  options.render.num_threads = 1;
  return options;
}

ExposureMode ParseExposureMode(const std::string& text) {
  if (text == "auto") return ExposureMode::kAuto;
  if (text == "times") return ExposureMode::kTimes;
  if (text == "affine") return ExposureMode::kAffine;
  if (text == "off") return ExposureMode::kOff;
  throw InputError("option mapping.exposure", "must be auto, times, affine or off");
}

void MapperOptions::Validate() const {
  ValidateSeeding(seeding);
  ValidatePyramid(pyramid);
  Require(sampling.new_keyframe_uses >= 0, "mapping.sampling.new_keyframe_uses",
          "must be non-negative");
  Require(sampling.refill == "uniform" || sampling.refill == "loss", "mapping.sampling.refill",
          "must be uniform or loss");
  Require(std::isfinite(extent.camera_factor) && extent.camera_factor >= 0.0,
          "mapping.extent.camera_factor", "must be finite and non-negative");
  Require(std::isfinite(extent.depth_factor) && extent.depth_factor >= 0.0,
          "mapping.extent.depth_factor", "must be finite and non-negative");
  Require(extent.camera_factor > 0.0 || extent.depth_factor > 0.0, "mapping.extent",
          "camera_factor and depth_factor cannot both be 0");
  ParseExposureMode(exposure);
  trainer.Validate("mapping.trainer.");
}

}  // namespace mgso::mapping
