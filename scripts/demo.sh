#!/usr/bin/env bash
# Sets up, builds and runs MGSO's main job on the built-in default input: the default
# synthetic sequence (room scene, 300 frames, 640×480, 30 fps) generated into out/default,
# then the odometry on it (out/default_odometry: trajectory, points, metrics with the ATE)
# and a 3DGS map trained on its ground-truth poses at half resolution (out/default_map:
# map.ply, held-out PSNR/SSIM, renders). The online mapper joining the two comes later.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
BUILD_DIR=${MGSO_BUILD_DIR:-build}
MGSO="$BUILD_DIR/bin/mgso"
"$MGSO" synth out/default
"$MGSO" info out/default
"$MGSO" odometry out/default --output out/default_odometry
"$MGSO" train out/default --output out/default_map --scale 0.5 --iterations 2000
