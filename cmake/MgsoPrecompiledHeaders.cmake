# Precompiled headers: the standard library and Eigen for every library, app and
# benchmark source, GoogleTest besides for every test, each built once (by mgso_pch_library
# and mgso_pch_test) and reused by every target of its kind (REUSE_FROM). A file whose flags
# do not match the header's (for example CGAL's -frounding-math) parses normally instead.
# MGSO_PCH=OFF turns them off.
set(MGSO_PCH_LIBRARY_HEADERS
    <algorithm> <array> <cmath> <cstdint> <functional> <map> <memory> <optional> <string>
    <string_view> <utility> <vector> <Eigen/Core> <Eigen/Geometry>)
set(MGSO_PCH_TEST_HEADERS ${MGSO_PCH_LIBRARY_HEADERS} <filesystem> <gtest/gtest.h>)

if(MGSO_PCH)
  add_library(mgso_pch_library OBJECT ${PROJECT_SOURCE_DIR}/cmake/pch/empty.cc)
  target_link_libraries(mgso_pch_library PRIVATE mgso_compile_options Eigen3::Eigen)
  target_precompile_headers(mgso_pch_library PRIVATE ${MGSO_PCH_LIBRARY_HEADERS})
  if(MGSO_BUILD_TESTS)
    add_library(mgso_pch_test OBJECT ${PROJECT_SOURCE_DIR}/cmake/pch/empty.cc)
    target_link_libraries(mgso_pch_test PRIVATE mgso_compile_options Eigen3::Eigen GTest::gtest)
    target_compile_definitions(mgso_pch_test PRIVATE
      MGSO_SHARED_DATA_DIR="${MGSO_SHARED_DATA_DIR}")
    target_precompile_headers(mgso_pch_test PRIVATE ${MGSO_PCH_TEST_HEADERS})
  endif()
endif()

# mgso_use_pch(<target> library|test)
function(mgso_use_pch target kind)
  if(MGSO_PCH)
    target_precompile_headers(${target} REUSE_FROM mgso_pch_${kind})
  endif()
endfunction()
