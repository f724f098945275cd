# 3D Gaussian Splatting on the CPU: the Gaussian store, projection and its VJP, the tile
# rasterizer forward and backward, L1 + SSIM loss, Adam, densification, PLY, training.
mgso_add_library(NAME splat
  SRCS gaussians.cc projected.cc
       covariance.cc spherical_harmonics.cc projection.cc
       tile_binning.cc rasterizer.cc reference_rasterizer.cc
       image_loss.cc
       adam.cc densification.cc splat_ply.cc
       renderer.cc initialization.cc trainer.cc
  DEPS mgso::util mgso::geometry mgso::camera mgso::image mgso::io
  PRIVATE_DEPS TBB::tbb)

mgso_add_test(NAME splat
  SRCS gaussians_test.cc
       covariance_test.cc spherical_harmonics_test.cc projection_test.cc
       rasterizer_test.cc
       image_loss_test.cc
       adam_test.cc densification_test.cc splat_ply_test.cc
       renderer_test.cc initialization_test.cc trainer_test.cc
  DEPS mgso::splat)
# Adam's update loop vectorizes with the exact square root only without errno (adam.cc).
set_source_files_properties(adam.cc PROPERTIES COMPILE_OPTIONS -fno-math-errno)
