#!/usr/bin/env bash
# Builds mgso, the `mgso run` end-to-end test and the unit tests of the threaded parts (the
# densification's PointStage, the reader, the threaded runner, the thread pools with their
# own workers and the mapper's helper threads) with ThreadSanitizer
# (build-tsan/) and runs them: a data race or lock-order inversion in any run makes mgso or
# the test exit 66. About 20 min to build and 6 min to run on 2 cores. docs/system.md.
# Arguments go to the end-to-end test (e.g. --gtest_filter=...).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${MGSO_TSAN_BUILD_DIR:-build-tsan}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMGSO_TSAN=ON \
  -DMGSO_BUILD_BENCHMARKS=OFF
cmake --build "$BUILD_DIR" -j"$(nproc)" --target mgso run_command_test mgso_odometry_test \
  mgso_system_test mgso_util_test mgso_mapping_test
# OpenCV's own thread pool is not instrumented: keep it to one thread.
export OPENCV_FOR_THREADS_NUM=1
export TSAN_OPTIONS="suppressions=$PWD/tests/tsan.supp halt_on_error=1 exitcode=66"
"$BUILD_DIR/bin/mgso_odometry_test" --gtest_filter='PointStage.*'
"$BUILD_DIR/bin/mgso_system_test" --gtest_filter='FrameReader.*:RunSlam.Threaded*'
"$BUILD_DIR/bin/mgso_util_test" --gtest_filter='ThreadPool.*'
"$BUILD_DIR/bin/mgso_mapping_test" --gtest_filter='Mapper.IdleHelperThreads*'
"$BUILD_DIR/bin/run_command_test" "$@"
