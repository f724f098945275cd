#!/usr/bin/env bash
# Builds MGSO and its whole test suite with AddressSanitizer + UndefinedBehaviorSanitizer
# (MGSO_ASAN, build-asan/, RelWithDebInfo) and runs every ctest test in it: an invalid memory
# access, a leak or undefined behaviour fails the test that meets it (UBSan does not recover,
# LeakSanitizer reports at exit). Suppressions (third-party code only) are in tests/lsan.supp.
# Slow: about 270 build steps, each slower than in Release, and tests several times slower.
# docs/reliability.md. Arguments go to ctest (e.g. -L io, -R Ply); MGSO_TARGETS builds only
# those targets (ctest then runs the tests of the binaries built), e.g.
#   MGSO_TARGETS="mgso_io_test mgso_fuzz_test" scripts/sanitize_check.sh
# Every test has a 30 min limit, but the synthetic-accuracy runs (OdometryAccuracy.*,
# PointCloudQuality.*: 300-frame 640x480 sequences, ~1 min each in Release, up to 18 min
# under the sanitizers on 2 quiet cores) have 2 h (SANITIZED_TIMEOUT in tests/CMakeLists.txt).
# The whole suite takes about 45 min on 2 quiet cores. MGSO_SANITIZE_QUICK=1 leaves those
# seven out (about 20 min): their code is what the shorter end-to-end runs and the module
# tests execute, on smaller inputs.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${MGSO_ASAN_BUILD_DIR:-build-asan}
JOBS=${MGSO_JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMGSO_ASAN=ON \
  -DMGSO_BUILD_BENCHMARKS=OFF
TARGETS=()
for target in ${MGSO_TARGETS:-}; do TARGETS+=(--target "$target"); done
cmake --build "$BUILD_DIR" -j"$JOBS" "${TARGETS[@]}"
# OpenCV's own thread pool starts threads that live past main; one thread keeps its reports
# (if any) ours.
export OPENCV_FOR_THREADS_NUM=1
# OpenCV's gPhoto2 backend probes USB cameras whenever a video is opened, and libgphoto2
# leaks libusb's device list each time (third-party; tests/lsan.supp). No test uses a gPhoto2
# camera: keep that backend off.
export OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
EXCLUDE=()
if [[ "${MGSO_SANITIZE_QUICK:-0}" == 1 ]]; then
  EXCLUDE=(-E '^(OdometryAccuracy|PointCloudQuality)\.')
fi
ctest --test-dir "$BUILD_DIR" -j"$JOBS" --output-on-failure --timeout 1800 "${EXCLUDE[@]}" "$@"
