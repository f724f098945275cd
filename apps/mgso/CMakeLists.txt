# The `mgso` command line: one binary, one file per subcommand, no logic of its own beyond
# parsing options and calling the library.
add_executable(mgso
  main.cc
  command_calib.cc
  command_eval.cc
  command_info.cc
  command_odometry.cc
  command_run.cc
  command_synth.cc
  command_train.cc
  command_view.cc
  interrupt.cc)
target_include_directories(mgso PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(mgso PRIVATE mgso::util mgso::camera mgso::io mgso::synth mgso::system mgso::viewer CLI11::CLI11 mgso_compile_options)
add_dependencies(mgso mgso_viewer_assets)
