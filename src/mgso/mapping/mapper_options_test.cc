#include "mgso/mapping/mapper_options.h"

#include <string>

#include <gtest/gtest.h>

#include "mgso/util/error.h"
#include "mgso/util/options.h"

namespace mgso::mapping {
namespace {

std::string ValidationSource(const MapperOptions& options) {
  try {
    options.Validate();
  } catch (const InputError& error) {
    return error.source();
  }
  return "";
}

TEST(MapperOptions, DefaultsAreValidAndFollowThePaper) {
  const MapperOptions options;
  EXPECT_NO_THROW(options.Validate());
  EXPECT_EQ(options.trainer.densification.strategy, "absgs");
  EXPECT_EQ(options.trainer.densification.interval, 1000);
  EXPECT_EQ(options.trainer.densification.opacity_reset_interval, 0);
  EXPECT_EQ(options.pyramid.sub_level_uses, (std::vector<int>{8}));
  EXPECT_EQ(options.seeding.gaussians.sh_degree, 0);
  // Where the mapper departs from 3DGS, for the iterations an online CPU mapper gets
  // (mapper_options.h, docs/mapping.md): a higher initial opacity, a capped initial scale.
  EXPECT_EQ(options.seeding.gaussians.initial_opacity, 0.5f);
  EXPECT_EQ(splat::InitializationOptions{}.initial_opacity, 0.1f);  // 3DGS's, for mgso train
  EXPECT_EQ(options.seeding.max_pixel_scale, 10.0);
  // Colour and log-scale rates × 4, the position rate × 2; opacity and rotation as 3DGS's,
  // which mgso train keeps.
  const splat::AdamOptions gs;
  const splat::AdamOptions& adam = options.trainer.adam;
  EXPECT_DOUBLE_EQ(adam.color_lr, 4 * gs.color_lr);
  EXPECT_DOUBLE_EQ(adam.log_scale_lr, 4 * gs.log_scale_lr);
  EXPECT_DOUBLE_EQ(adam.position_lr_init, 2 * gs.position_lr_init);
  EXPECT_DOUBLE_EQ(adam.position_lr_final, gs.position_lr_final);
  EXPECT_DOUBLE_EQ(adam.opacity_lr, gs.opacity_lr);
  EXPECT_DOUBLE_EQ(adam.rotation_lr, gs.rotation_lr);
  EXPECT_DOUBLE_EQ(adam.sh_rest_lr, gs.sh_rest_lr);
}

TEST(MapperOptions, ErrorsNameTheMappingKey) {
  MapperOptions options;
  options.seeding.alpha_threshold = 0.0;
  EXPECT_EQ(ValidationSource(options), "option mapping.seeding.alpha_threshold");

  options = MapperOptions();
  options.pyramid.sub_level_uses = {8, -1};
  EXPECT_EQ(ValidationSource(options), "option mapping.pyramid.sub_level_uses");

  options = MapperOptions();
  options.seeding.gaussians.initial_opacity = 1.5f;
  EXPECT_EQ(ValidationSource(options), "option mapping.seeding.gaussians.initial_opacity");

  options = MapperOptions();
  options.trainer.adam.eps = 0.0;
  EXPECT_EQ(ValidationSource(options), "option mapping.trainer.adam.eps");

  options = MapperOptions();
  options.trainer.render.projection.near_plane = -1.0f;
  EXPECT_EQ(ValidationSource(options), "option mapping.trainer.render.projection.near_plane");

  options = MapperOptions();
  options.sampling.new_keyframe_uses = -1;
  EXPECT_EQ(ValidationSource(options), "option mapping.sampling.new_keyframe_uses");
}

TEST(MapperOptions, EveryFieldHasAKeyThatCanBeSet) {
  MapperOptions options;
  const auto flat = FlattenOptions(options);
  bool found_threshold = false;
  for (const auto& [key, value] : flat) {
    if (key == "seeding.alpha_threshold") found_threshold = true;
  }
  EXPECT_TRUE(found_threshold);
  SetOption(options, "pyramid.sub_level_uses", "[4, 4, 4]", "test");
  SetOption(options, "trainer.densification.interval", "500", "test");
  EXPECT_EQ(options.pyramid.num_sub_levels(), 3);
  EXPECT_EQ(options.trainer.densification.interval, 500);
  EXPECT_NO_THROW(options.Validate());
}

}  // namespace
}  // namespace mgso::mapping
