# The MGSO pipeline: configuration, the odometry run, (later) the threads joining tracking
# and mapping, and the outputs.
mgso_add_library(NAME system
  SRCS config.cc frame_reader.cc load_shedding.cc odometry_run.cc output_folder.cc run_outputs.cc slam_inline.cc
       slam_run.cc slam_threaded.cc train_run.cc
  DEPS mgso::util mgso::io mgso::odometry mgso::densify mgso::mapping mgso::eval mgso::splat nlohmann_json::nlohmann_json)
mgso_add_test(NAME system SRCS frame_reader_test.cc load_shedding_test.cc output_folder_test.cc slam_run_test.cc train_run_test.cc DEPS mgso::system mgso::synth)
