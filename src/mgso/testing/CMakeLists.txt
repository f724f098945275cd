# Test helpers shared by every module's tests (numeric differentiation, temp folders).
if(MGSO_BUILD_TESTS)
  add_library(mgso_testing STATIC temp_dir.cc)
  target_include_directories(mgso_testing PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(mgso_testing PUBLIC Eigen3::Eigen GTest::gtest PRIVATE mgso_compile_options)
  target_compile_definitions(mgso_testing PRIVATE MGSO_SHARED_DATA_DIR="${MGSO_SHARED_DATA_DIR}")
endif()
