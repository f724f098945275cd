# Test helpers shared by the modules' tests: numeric differentiation, temporary folders,
# InputError matchers, and each module's fixtures (*_test_util.h: synthetic scenes and
# sequences, odometry references with true depth, dataset files, mapper events, Lie group
# samples). The fixtures are header-only and include their module's headers, so a test that
# uses one links that module (as it does anyway).
if(MGSO_BUILD_TESTS)
  add_library(mgso_testing STATIC temp_dir.cc)
  target_include_directories(mgso_testing PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(mgso_testing PUBLIC Eigen3::Eigen GTest::gtest PRIVATE mgso_compile_options)
  target_compile_definitions(mgso_testing PRIVATE MGSO_SHARED_DATA_DIR="${MGSO_SHARED_DATA_DIR}")
endif()
