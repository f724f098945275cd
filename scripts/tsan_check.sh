#!/usr/bin/env bash
# Builds mgso and the `mgso run` end-to-end test with ThreadSanitizer (build-tsan/) and runs
# the test: a data race or lock-order inversion in any run makes mgso exit 66 and the test
# fail. About 15 min to build and 5 min to run on 2 cores. docs/system.md.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${MGSO_TSAN_BUILD_DIR:-build-tsan}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMGSO_TSAN=ON \
  -DMGSO_BUILD_BENCHMARKS=OFF
cmake --build "$BUILD_DIR" -j"$(nproc)" --target mgso run_command_test
# OpenCV's own thread pool is not instrumented: keep it to one thread.
OPENCV_FOR_THREADS_NUM=1 \
  TSAN_OPTIONS="suppressions=$PWD/tests/tsan.supp halt_on_error=1 exitcode=66" \
  "$BUILD_DIR/bin/run_command_test" "$@"
