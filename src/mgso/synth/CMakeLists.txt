# Synthetic sequences: ray-traced textured scenes with exact poses, depth and intrinsics.
mgso_add_library(NAME synth
  SRCS bvh.cc canvas.cc furniture.cc lighting.cc lightmap.cc noise.cc photometric_effects.cc
       synthetic_dataset.cc
       primitives.cc renderer.cc scene.cc scene_builder.cc scene_library.cc scene_office.cc
       scene_room.cc sequence.cc sequence_writer.cc synth_options.cc texture.cc
       texture_generators.cc trajectory.cc
  DEPS mgso::util mgso::geometry mgso::image mgso::camera mgso::io Eigen3::Eigen)

mgso_add_test(NAME synth
  SRCS photometric_effects_test.cc primitives_test.cc renderer_test.cc sequence_test.cc
       sequence_writer_test.cc texture_test.cc trajectory_test.cc
  DEPS mgso::synth)
