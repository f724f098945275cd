# Compiler flags shared by every MGSO target (through the mgso_compile_options
# interface target, so that third-party code is not affected).
add_library(mgso_compile_options INTERFACE)

target_compile_options(mgso_compile_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align
  -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2
  -Wimplicit-fallthrough)
# GCC 12 reports false positives inside Eigen's AVX-512 kernels (-march=native); they are not
# actionable in our code, so they are silenced rather than made errors.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(mgso_compile_options INTERFACE
    -Wno-maybe-uninitialized -Wno-uninitialized -Wno-array-bounds -Wno-restrict)
endif()
if(MGSO_WERROR)
  target_compile_options(mgso_compile_options INTERFACE -Werror)
endif()

if(MGSO_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native MGSO_HAS_MARCH_NATIVE)
  if(MGSO_HAS_MARCH_NATIVE)
    target_compile_options(mgso_compile_options INTERFACE -march=native)
  endif()
endif()

# Release builds keep assertions of Eigen off but keep frame pointers for perf.
target_compile_options(mgso_compile_options INTERFACE
  $<$<CONFIG:Release>:-O3 -fno-omit-frame-pointer>
  $<$<CONFIG:RelWithDebInfo>:-O2 -g -fno-omit-frame-pointer>)

# Debug builds fill Eigen matrices with NaN so that an uninitialised value
# cannot hide (as Basalt does).
target_compile_definitions(mgso_compile_options INTERFACE
  $<$<CONFIG:Debug>:EIGEN_INITIALIZE_MATRICES_BY_NAN>)

if(MGSO_ASAN)
  target_compile_options(mgso_compile_options INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(mgso_compile_options INTERFACE -fsanitize=address,undefined)
endif()
# The fuzz build (scripts/fuzz.sh): libFuzzer's coverage instrumentation everywhere (the
# fuzz executables link -fsanitize=fuzzer themselves), AddressSanitizer and UBSan, which
# stops at the first report so that libFuzzer keeps the input.
if(MGSO_FUZZ)
  target_compile_options(mgso_compile_options INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
  target_link_options(mgso_compile_options INTERFACE -fsanitize=address,undefined)
endif()
if(MGSO_TSAN)
  target_compile_options(mgso_compile_options INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(mgso_compile_options INTERFACE -fsanitize=thread)
endif()
