#!/usr/bin/env bash
# Configures and builds MGSO (Release) into build/. Extra arguments go to CMake's configure
# step, e.g. scripts/build.sh -DMGSO_ASAN=ON. Set MGSO_BUILD_DIR to build elsewhere, and
# MGSO_TARGETS to build only those targets (e.g. MGSO_TARGETS=mgso: the binary alone, as
# scripts/demo.sh does; default: everything, tests and benchmarks included).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${MGSO_BUILD_DIR:-build}
JOBS=${MGSO_JOBS:-$(nproc)}
GENERATOR=()
if command -v ninja >/dev/null 2>&1 && [[ ! -f "$BUILD_DIR/Makefile" ]]; then GENERATOR=(-G Ninja); fi
cmake -S . -B "$BUILD_DIR" "${GENERATOR[@]}" -DCMAKE_BUILD_TYPE=Release "$@"
TARGETS=()
for target in ${MGSO_TARGETS:-}; do TARGETS+=(--target "$target"); done
cmake --build "$BUILD_DIR" -j "$JOBS" "${TARGETS[@]}"
