# Synthetic sequences: ray-traced textured scenes with exact poses, depth and intrinsics.
mgso_add_library(NAME synth
  SRCS bvh.cc canvas.cc furniture.cc lighting.cc lightmap.cc noise.cc photometric_effects.cc
       render_cache.cc scene_bake.cc synthetic_dataset.cc
       primitives.cc renderer.cc scene.cc scene_builder.cc scene_library.cc scene_office.cc
       scene_room.cc sequence.cc sequence_writer.cc synth_options.cc texture.cc
       texture_generators.cc trajectory.cc
  DEPS mgso::util mgso::geometry mgso::image mgso::camera mgso::io Eigen3::Eigen)

mgso_add_test(NAME synth
  SRCS photometric_effects_test.cc primitives_test.cc render_cache_test.cc renderer_test.cc
       sequence_test.cc
       sequence_writer_test.cc texture_test.cc trajectory_test.cc
  DEPS mgso::synth)

# The render cache's version: a hash of the sources that decide what the renderer draws
# (synth, geometry, image, util) and of the build settings, regenerated when one changes.
file(GLOB mgso_render_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/mgso/synth/*.cc ${PROJECT_SOURCE_DIR}/src/mgso/synth/*.h
     ${PROJECT_SOURCE_DIR}/src/mgso/geometry/*.cc ${PROJECT_SOURCE_DIR}/src/mgso/geometry/*.h
     ${PROJECT_SOURCE_DIR}/src/mgso/image/*.cc ${PROJECT_SOURCE_DIR}/src/mgso/image/*.h
     ${PROJECT_SOURCE_DIR}/src/mgso/util/*.cc ${PROJECT_SOURCE_DIR}/src/mgso/util/*.h)
list(FILTER mgso_render_sources EXCLUDE REGEX "(_test\\.cc|_test_util\\.h|_bench\\.cc)$")
list(SORT mgso_render_sources)
set(mgso_render_list ${CMAKE_CURRENT_BINARY_DIR}/render_cache_sources.txt)
string(JOIN "\n" mgso_render_list_text ${mgso_render_sources}
       "compiler ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
       "build ${CMAKE_BUILD_TYPE} native=${MGSO_NATIVE} asan=${MGSO_ASAN} tsan=${MGSO_TSAN}")
file(CONFIGURE OUTPUT ${mgso_render_list} CONTENT "${mgso_render_list_text}\n")
set(mgso_render_version ${CMAKE_CURRENT_BINARY_DIR}/generated/mgso/synth/render_cache_version.h)
add_custom_command(
  OUTPUT ${mgso_render_version}
  COMMAND ${CMAKE_COMMAND} -DLIST=${mgso_render_list} -DOUTPUT=${mgso_render_version}
          -P ${PROJECT_SOURCE_DIR}/cmake/RenderCacheVersion.cmake
  DEPENDS ${mgso_render_sources} ${mgso_render_list}
          ${PROJECT_SOURCE_DIR}/cmake/RenderCacheVersion.cmake
  COMMENT "Hashing the renderer's sources for the render cache"
  VERBATIM)
target_sources(mgso_synth PRIVATE ${mgso_render_version})
target_include_directories(mgso_synth PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
