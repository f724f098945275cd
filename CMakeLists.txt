cmake_minimum_required(VERSION 3.22)
project(mgso VERSION 0.1.0 LANGUAGES CXX)

# ---------------------------------------------------------------------------
# Build options
# ---------------------------------------------------------------------------
option(MGSO_BUILD_TESTS "Build unit and end-to-end tests" ON)
option(MGSO_BUILD_BENCHMARKS "Build Google Benchmark programs under bench/" ON)
option(MGSO_WERROR "Treat compiler warnings as errors" OFF)
option(MGSO_ASAN "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(MGSO_TSAN "Build with ThreadSanitizer" OFF)
option(MGSO_FUZZ "Build the libFuzzer executables under fuzz/ (clang; scripts/fuzz.sh)" OFF)
option(MGSO_NATIVE "Optimize for the build machine's CPU (-march=native)" ON)

if(MGSO_ASAN AND MGSO_TSAN)
  message(FATAL_ERROR "MGSO_ASAN and MGSO_TSAN cannot be combined")
endif()
if(MGSO_FUZZ AND (MGSO_ASAN OR MGSO_TSAN))
  message(FATAL_ERROR "MGSO_FUZZ brings its own sanitizers: do not combine it with MGSO_ASAN or MGSO_TSAN")
endif()
if(MGSO_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MGSO_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE OFF)

# All executables land in build/bin (the README points there).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/MgsoCompileOptions.cmake)
include(cmake/MgsoModule.cmake)

# ---------------------------------------------------------------------------
# Dependencies (all from Debian packages; scripts/setup.sh installs them)
# ---------------------------------------------------------------------------
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d)
find_package(TBB REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nanoflann REQUIRED)
# CGAL (header-only; 2D Delaunay triangulation in densify) adds -frounding-math to its users.
find_package(CGAL 5 REQUIRED)
# libzip (optional: DSO folders with images.zip). Its CMake package needs the zip tools,
# so use pkg-config.
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(LIBZIP QUIET IMPORTED_TARGET libzip)
endif()

if(MGSO_BUILD_TESTS)
  enable_testing()
  # Every test process shares one render cache (src/mgso/synth/render_cache.h): each
  # synthetic scene is built and each view rendered once per suite run, not once per test.
  # It lives for one run (a few GB at its peak): emptied before the first test and after
  # the last (the fixture's setup and cleanup).
  set(MGSO_RENDER_CACHE_DIR ${CMAKE_BINARY_DIR}/render-cache)
  set(MGSO_TEST_ENVIRONMENT "MGSO_RENDER_CACHE=${MGSO_RENDER_CACHE_DIR}")
  add_test(NAME RenderCache.EmptyBeforeTheSuite
           COMMAND ${CMAKE_COMMAND} -E rm -rf ${MGSO_RENDER_CACHE_DIR})
  add_test(NAME RenderCache.EmptyAfterTheSuite
           COMMAND ${CMAKE_COMMAND} -E rm -rf ${MGSO_RENDER_CACHE_DIR})
  set_tests_properties(RenderCache.EmptyBeforeTheSuite PROPERTIES FIXTURES_SETUP render_cache)
  set_tests_properties(RenderCache.EmptyAfterTheSuite PROPERTIES FIXTURES_CLEANUP render_cache)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(MGSO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Test data shipped beside the project (real dataset files for format tests).
set(MGSO_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with real dataset files used by format tests")

add_subdirectory(src/mgso)
add_subdirectory(apps)
if(MGSO_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(MGSO_BUILD_TESTS OR MGSO_FUZZ)
  add_subdirectory(fuzz)
endif()
if(MGSO_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
