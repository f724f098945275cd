#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite (unit + end-to-end). Exits non-zero when
# any test fails. This is the README's test command and what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh "$@"
BUILD_DIR=${MGSO_BUILD_DIR:-build}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "${MGSO_JOBS:-$(nproc)}" --timeout 900
