# Helpers that make every module look the same (after COLMAP's macros):
#
#   mgso_add_library(NAME util
#                    SRCS error.cc progress.cc
#                    DEPS spdlog::spdlog)
#     -> static library target mgso_util, alias mgso::util, include root src/.
#
#   mgso_add_test(NAME util SRCS bounded_queue_test.cc DEPS mgso::util)
#     -> one test binary mgso_util_test per module, every TEST registered in CTest.
#
#   mgso_add_benchmark(NAME splat SRCS rasterizer_bench.cc DEPS mgso::splat)
function(mgso_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS;PRIVATE_DEPS" ${ARGN})
  set(target mgso_${ARG_NAME})
  if(ARG_SRCS)
    add_library(${target} STATIC ${ARG_SRCS})
    target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(${target} PUBLIC ${ARG_DEPS} PRIVATE mgso_compile_options ${ARG_PRIVATE_DEPS})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(${target} INTERFACE ${ARG_DEPS})
  endif()
  add_library(mgso::${ARG_NAME} ALIAS ${target})
endfunction()

function(mgso_add_test)
  if(NOT MGSO_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS;LABELS" ${ARGN})
  set(target mgso_${ARG_NAME}_test)
  add_executable(${target} ${ARG_SRCS})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} mgso_testing GTest::gtest_main GTest::gmock
                        mgso_compile_options)
  target_compile_definitions(${target} PRIVATE
    MGSO_SHARED_DATA_DIR="${MGSO_SHARED_DATA_DIR}")
  gtest_discover_tests(${target}
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${ARG_NAME};${ARG_LABELS}" ENVIRONMENT "${MGSO_TEST_ENVIRONMENT}"
               FIXTURES_REQUIRED render_cache)
endfunction()

function(mgso_add_benchmark)
  if(NOT MGSO_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  set(target mgso_${ARG_NAME}_bench)
  add_executable(${target} ${ARG_SRCS})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} benchmark::benchmark mgso_compile_options)
endfunction()
