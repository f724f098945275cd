#!/usr/bin/env bash
# Sets up, builds and runs MGSO's main job on the built-in default input: the default
# synthetic sequence (room scene, 300 frames, 640×480, 30 fps) generated into out/default,
# then the whole system on it in real time (out/default_run: trajectory, 3DGS map, points,
# metrics with the ATE and the map's PSNR at the estimated poses, renders) and a report of
# the run with plots (out/default_run/report).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# Only the binary: the tests and benchmarks are scripts/test.sh's (a third of the build).
MGSO_TARGETS=mgso scripts/build.sh
BUILD_DIR=${MGSO_BUILD_DIR:-build}
MGSO="$BUILD_DIR/bin/mgso"
"$MGSO" synth out/default
"$MGSO" info out/default
"$MGSO" run out/default --output out/default_run --realtime
"$MGSO" eval report out/default_run --no-render
