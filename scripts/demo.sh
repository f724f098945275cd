#!/usr/bin/env bash
# Sets up, builds and runs MGSO's main job on the built-in default input.
# (Foundation stage: reads the bundled EuRoC cam0 calibration and prints the undistorted
# camera; the dataset and SLAM stages extend this to the full run.)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
BUILD_DIR=${MGSO_BUILD_DIR:-build}
"$BUILD_DIR/bin/mgso" calib config/euroc_cam0.txt
