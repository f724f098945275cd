# The browser viewer (`mgso view`, `mgso run --view`): the HTTP server (cpp-httplib), what
# it serves of a finished or a live run, and the front end in web/ (built with npm; see
# docs/viewer.md).
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

mgso_add_library(NAME viewer
  SRCS map_versions.cc served_files.cc run_data.cc viewer_state.cc viewer_server.cc
  DEPS mgso::util mgso::geometry mgso::image mgso::camera mgso::io mgso::odometry mgso::splat
       mgso::eval mgso::system nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::CPP_HTTPLIB)

mgso_add_test(NAME viewer
  SRCS map_versions_test.cc served_files_test.cc run_data_test.cc viewer_state_test.cc
       viewer_server_test.cc
  DEPS mgso::viewer PkgConfig::CPP_HTTPLIB)

# The front end: node build.mjs bundles web/src with esbuild into <bin>/viewer, beside the
# mgso binary (what DefaultAssetsFolder() serves). Needs web/node_modules (scripts/setup.sh
# runs `npm ci` there); without it the viewer serves a page that says how to build it.
set(MGSO_VIEWER_WEB ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(MGSO_VIEWER_ASSETS_DIR ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/viewer)
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE AND EXISTS ${MGSO_VIEWER_WEB}/node_modules)
  file(GLOB MGSO_VIEWER_WEB_SOURCES CONFIGURE_DEPENDS ${MGSO_VIEWER_WEB}/src/*.js
       ${MGSO_VIEWER_WEB}/*.html ${MGSO_VIEWER_WEB}/*.css ${MGSO_VIEWER_WEB}/build.mjs
       ${MGSO_VIEWER_WEB}/package-lock.json)
  add_custom_command(
    OUTPUT ${MGSO_VIEWER_ASSETS_DIR}/viewer.js ${MGSO_VIEWER_ASSETS_DIR}/index.html
    COMMAND ${NODE_EXECUTABLE} ${MGSO_VIEWER_WEB}/build.mjs ${MGSO_VIEWER_ASSETS_DIR}
    DEPENDS ${MGSO_VIEWER_WEB_SOURCES}
    WORKING_DIRECTORY ${MGSO_VIEWER_WEB}
    COMMENT "Building the viewer's front end")
  add_custom_target(mgso_viewer_assets ALL
                    DEPENDS ${MGSO_VIEWER_ASSETS_DIR}/viewer.js ${MGSO_VIEWER_ASSETS_DIR}/index.html)
  set(MGSO_VIEWER_FRONT_END ON CACHE INTERNAL "the viewer's front end is built")
else()
  message(WARNING "The viewer's front end is not built (no node, or no ${MGSO_VIEWER_WEB}/node_modules: "
                  "run scripts/setup.sh): `mgso view` will serve a page saying so.")
  add_custom_target(mgso_viewer_assets)
  set(MGSO_VIEWER_FRONT_END OFF CACHE INTERNAL "the viewer's front end is built")
endif()
