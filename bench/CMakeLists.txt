# Google Benchmark programs: build/bin/mgso_<name>_bench. Speed is reported here, never
# asserted in tests (shared, noisy machines).
mgso_add_benchmark(NAME image SRCS image_bench.cc DEPS mgso::image)
mgso_add_benchmark(NAME odometry SRCS odometry_bench.cc DEPS mgso::odometry mgso::synth)
# A command printing a table rather than a Google Benchmark: one run is the measurement.
if(MGSO_BUILD_BENCHMARKS)
  add_executable(mgso_odometry_sequence_bench odometry_sequence_bench.cc)
  target_link_libraries(mgso_odometry_sequence_bench PRIVATE mgso::odometry mgso::synth
                        mgso_compile_options)
endif()
if(MGSO_BUILD_BENCHMARKS)
  add_executable(mgso_splat_training_bench splat_training_bench.cc)
  target_link_libraries(mgso_splat_training_bench PRIVATE mgso::splat mgso_compile_options)
endif()
mgso_add_benchmark(NAME splat_rasterizer SRCS splat_rasterizer_bench.cc DEPS mgso::splat)
mgso_add_benchmark(NAME densify SRCS densify_bench.cc DEPS mgso::densify mgso::odometry mgso::synth)
if(MGSO_BUILD_BENCHMARKS)
  add_executable(mgso_point_cloud_bench point_cloud_bench.cc)
  target_link_libraries(mgso_point_cloud_bench PRIVATE mgso::system mgso::synth mgso_compile_options)
endif()
# The mapper's costs at 640×480 (docs/mapping.md); one run is the measurement.
if(MGSO_BUILD_BENCHMARKS)
  add_executable(mgso_mapping_bench mapping_bench.cc)
  target_link_libraries(mgso_mapping_bench PRIVATE mgso::mapping mgso::synth mgso_compile_options)
endif()
