# Fuzz targets for every parser a user's file reaches (docs/reliability.md, "Fuzzing"). The
# targets are plain functions (fuzz_targets.h): the normal build runs them over the committed
# corpus and regressions (mgso_fuzz_test, label fuzz); the fuzz build (MGSO_FUZZ=ON, clang,
# scripts/fuzz.sh) wraps each in a libFuzzer executable, build/bin/mgso_fuzz_<target>.
add_library(mgso_fuzz_targets STATIC
  fuzz_targets.cc fuzz_util.cc fuzz_calibration.cc fuzz_datasets.cc fuzz_files.cc
  fuzz_config.cc fuzz_archives.cc)
target_include_directories(mgso_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mgso_fuzz_targets
  PUBLIC mgso::util mgso::image mgso::camera mgso::io mgso::splat
  PRIVATE mgso_compile_options)

mgso_add_test(NAME fuzz SRCS fuzz_regression_test.cc DEPS mgso_fuzz_targets)
if(MGSO_BUILD_TESTS)
  target_compile_definitions(mgso_fuzz_test PRIVATE MGSO_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()

if(MGSO_FUZZ)
  # target name -> function in fuzz_targets.h
  set(MGSO_FUZZ_TARGETS
    camera_txt:FuzzCameraTxt euroc_sensor:FuzzEurocSensor euroc_csv:FuzzEurocCsv
    tum_list:FuzzTumList replica_traj:FuzzReplicaTraj trajectory:FuzzTrajectory
    dso_times:FuzzDsoTimes splat_ply:FuzzSplatPly point_cloud_ply:FuzzPointCloudPly
    config_yaml:FuzzConfigYaml option_override:FuzzOptionOverride
    zip_archive:FuzzZipArchive image_decode:FuzzImageDecode)
  add_custom_target(mgso_fuzz_all)
  foreach(entry IN LISTS MGSO_FUZZ_TARGETS)
    string(REPLACE ":" ";" parts ${entry})
    list(GET parts 0 name)
    list(GET parts 1 function)
    add_executable(mgso_fuzz_${name} libfuzzer_main.cc)
    target_compile_definitions(mgso_fuzz_${name} PRIVATE MGSO_FUZZ_TARGET=${function})
    target_link_libraries(mgso_fuzz_${name} PRIVATE mgso_fuzz_targets mgso_compile_options)
    target_link_options(mgso_fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(mgso_fuzz_all mgso_fuzz_${name})
  endforeach()
endif()
