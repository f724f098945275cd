# The online Gaussian mapper: keyframe store, Gaussian seeding where the map is empty,
# times-of-use keyframe sampling, Gaussian-pyramid schedule, training loop.
# It consumes the odometry's events (odometry/odometry_events.h), and so depends on the
# odometry target; the odometry knows nothing of it.
mgso_add_library(NAME mapping
  SRCS mapper_options.cc keyframe_sampler.cc pyramid_schedule.cc seeding.cc mapper.cc
  DEPS mgso::util mgso::geometry mgso::image mgso::camera mgso::odometry mgso::splat)

mgso_add_test(NAME mapping
  SRCS keyframe_sampler_test.cc pyramid_schedule_test.cc mapper_options_test.cc
       seeding_test.cc mapper_test.cc mapper_synthetic_test.cc
  DEPS mgso::mapping mgso::synth)
