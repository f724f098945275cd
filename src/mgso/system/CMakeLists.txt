# The MGSO pipeline: configuration, the odometry run, (later) the threads joining tracking
# and mapping, and the outputs.
mgso_add_library(NAME system
  SRCS config.cc odometry_run.cc point_cloud_quality.cc slam_run.cc train_run.cc
  DEPS mgso::util mgso::io mgso::odometry mgso::densify mgso::mapping mgso::eval mgso::splat nlohmann_json::nlohmann_json)
