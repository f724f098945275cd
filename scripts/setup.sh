#!/usr/bin/env bash
# Installs every Debian package MGSO needs (Debian 12), then the viewer's front-end packages
# (npm ci from src/mgso/viewer/web/package-lock.json). Idempotent: when everything is
# already installed it only checks, in about a second. Runs apt-get as root (or through sudo
# when not root).
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git
  # libraries
  libeigen3-dev libopencv-dev libtbb-dev libspdlog-dev libfmt-dev libyaml-cpp-dev
  nlohmann-json3-dev libcli11-dev libnanoflann-dev libcgal-dev libgmp-dev libmpfr-dev libzip-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # scripts (realtime_bench.sh reads metrics.json)
  jq
  # fuzzing (scripts/fuzz.sh: clang's libFuzzer and sanitizer runtimes)
  clang libclang-rt-14-dev
  # the browser viewer: its HTTP server, and headless Chromium for its tests
  libcpp-httplib-dev chromium fonts-liberation
)
# Node.js and npm build the viewer's front end: Debian's, unless the machine already has a
# node and an npm (another nodejs package may bundle npm, and Debian's npm conflicts with it).
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  PACKAGES+=(nodejs npm)
fi

missing=()
for pkg in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$pkg")
done

# The front end's packages, exactly as the lockfile pins them, when they are missing or
# older than the lockfile (npm ci removes node_modules first).
install_front_end() {
  local web
  web="$(cd "$(dirname "$0")/.." && pwd)/src/mgso/viewer/web"
  local installed="$web/node_modules/.package-lock.json"
  if [[ -f "$installed" && ! "$web/package-lock.json" -nt "$installed" ]]; then
    echo "setup: viewer front-end packages present"
    return
  fi
  echo "setup: npm ci in $web"
  (cd "$web" && npm ci --no-audit --no-fund --loglevel=error)
}

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  install_front_end
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "setup: need root to install: ${missing[*]}" >&2
    exit 1
  fi
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
install_front_end
echo "setup: done"
