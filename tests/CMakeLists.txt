# End-to-end tests: they run the `mgso` binary as a user would, in scratch folders.
add_library(mgso_e2e_support STATIC run_command.cc)
target_include_directories(mgso_e2e_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mgso_e2e_support PUBLIC mgso_testing PRIVATE mgso_compile_options)

function(mgso_add_e2e_test name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE mgso_e2e_support GTest::gtest_main mgso_compile_options
                        ${ARGN})
  target_compile_definitions(${name} PRIVATE MGSO_BINARY="$<TARGET_FILE:mgso>"
                             MGSO_SHARED_DATA_DIR="${MGSO_SHARED_DATA_DIR}")
  add_dependencies(${name} mgso)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "e2e")
endfunction()

mgso_add_e2e_test(cli_test)
mgso_add_e2e_test(info_test mgso::image)
mgso_add_e2e_test(synth_reprojection_test mgso::io mgso::camera)
mgso_add_e2e_test(odometry_accuracy_test mgso::synth mgso::system)
mgso_add_e2e_test(point_cloud_quality_test mgso::synth mgso::system)
mgso_add_e2e_test(odometry_command_test mgso::io)
mgso_add_e2e_test(train_command_test mgso::io mgso::image mgso::splat)
mgso_add_e2e_test(eval_command_test mgso::eval mgso::image mgso::io)
mgso_add_e2e_test(run_command_test mgso::io mgso::splat)
