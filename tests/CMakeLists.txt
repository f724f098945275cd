# End-to-end tests: they run the `mgso` binary as a user would, in scratch folders.
add_library(mgso_e2e_support STATIC run_command.cc)
target_include_directories(mgso_e2e_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mgso_e2e_support PUBLIC mgso_testing PRIVATE mgso_compile_options)

# COST: ctest -j starts the longest tests first (on a fresh build there are no measured
# costs), so that they do not end the run alone. SANITIZED_TIMEOUT: the CTest limit (s) of
# each test in a sanitizer build (MGSO_ASAN, MGSO_TSAN), where it runs many times slower;
# otherwise ctest's --timeout applies.
function(mgso_add_e2e_test name)
  cmake_parse_arguments(ARG "" "COST;SANITIZED_TIMEOUT" "" ${ARGN})
  if(NOT ARG_COST)
    set(ARG_COST 10)
  endif()
  set(timeout_property "")
  if(ARG_SANITIZED_TIMEOUT AND (MGSO_ASAN OR MGSO_TSAN))
    set(timeout_property TIMEOUT ${ARG_SANITIZED_TIMEOUT})
  endif()
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE mgso_e2e_support GTest::gtest_main mgso_compile_options
                        ${ARG_UNPARSED_ARGUMENTS})
  target_compile_definitions(${name} PRIVATE MGSO_BINARY="$<TARGET_FILE:mgso>"
                             MGSO_SHARED_DATA_DIR="${MGSO_SHARED_DATA_DIR}")
  add_dependencies(${name} mgso)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "e2e" ENVIRONMENT "${MGSO_TEST_ENVIRONMENT}"
                                  FIXTURES_REQUIRED render_cache COST ${ARG_COST}
                                  ${timeout_property})
endfunction()

mgso_add_e2e_test(cli_test)
mgso_add_e2e_test(info_test mgso::image)
mgso_add_e2e_test(synth_reprojection_test mgso::io mgso::camera)
# The 300-frame 640x480 accuracy runs: ~1 min each in Release, up to 18 min under ASan +
# UBSan on 2 quiet cores (most of it rendering the sequence), more with the cores shared.
mgso_add_e2e_test(odometry_accuracy_test mgso::synth mgso::system COST 200
                  SANITIZED_TIMEOUT 7200)
mgso_add_e2e_test(point_cloud_quality_test mgso::synth mgso::system COST 100
                  SANITIZED_TIMEOUT 7200)
mgso_add_e2e_test(odometry_command_test mgso::io)
mgso_add_e2e_test(input_formats_test mgso::io mgso::camera opencv_core opencv_imgcodecs
                  opencv_videoio COST 20)
mgso_add_e2e_test(train_command_test mgso::io mgso::image mgso::splat COST 30)
mgso_add_e2e_test(eval_command_test mgso::eval mgso::image mgso::io)
mgso_add_e2e_test(run_command_test mgso::eval mgso::io mgso::splat COST 40)
mgso_add_e2e_test(stop_test mgso::io mgso::splat COST 40)
mgso_add_e2e_test(bad_input_test mgso::image)

# The viewer in headless Chromium (tests/viewer/*.mjs, puppeteer-core from the front end's
# node_modules): `mgso view` on a small run, and a short `mgso run --view`. Each gets an
# empty scratch folder. Without the front end's packages (scripts/setup.sh) they fail and
# say so rather than pass unrun.
# Under the sanitizers every step is several times slower: their time limits stretch.
set(MGSO_VIEWER_TEST_TIMEOUT 300)
set(MGSO_VIEWER_TEST_ENVIRONMENT "${MGSO_TEST_ENVIRONMENT}")
if(MGSO_ASAN OR MGSO_TSAN)
  set(MGSO_VIEWER_TEST_TIMEOUT 1800)
  list(APPEND MGSO_VIEWER_TEST_ENVIRONMENT "MGSO_TEST_TIME_SCALE=10")
endif()
foreach(viewer_test browser_test live_test)
  set(scratch ${CMAKE_BINARY_DIR}/viewer-tests/${viewer_test})
  if(MGSO_VIEWER_FRONT_END)
    add_test(NAME Viewer.${viewer_test}
             COMMAND sh -c "rm -rf \"$1\" && mkdir -p \"$1\" && exec \"$2\" \"$3\" --mgso \"$4\" --work \"$1\""
                     sh ${scratch} ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer/${viewer_test}.mjs
                     $<TARGET_FILE:mgso>)
  else()
    add_test(NAME Viewer.${viewer_test}
             COMMAND sh -c "echo 'the viewer front end is not built: run scripts/setup.sh, then rebuild' >&2; exit 1")
  endif()
  set_tests_properties(Viewer.${viewer_test} PROPERTIES LABELS "e2e;viewer"
                       TIMEOUT ${MGSO_VIEWER_TEST_TIMEOUT} COST 60
                       ENVIRONMENT "${MGSO_VIEWER_TEST_ENVIRONMENT}" FIXTURES_REQUIRED render_cache)
endforeach()
