#!/usr/bin/env bash
# Shows that a change left the behaviour alone (renames, moves, splits): builds the mgso
# binary of REV in a git worktree, runs it and the current build's binary on the same small
# synthetic sequence with `mgso odometry --deterministic` and `mgso run --deterministic`,
# and compares every output that depends on the computation byte for byte (trajectory and
# keyframes with their timestamps read as numbers, points, 3DGS map). Exits non-zero when
# any differs.
#
#   scripts/check_bit_equal.sh [--no-fp-contract] [REV]   (default REV: HEAD, i.e. against
#                                                          uncommitted work)
#
# --no-fp-contract builds both binaries (the current tree into out/bit_equal/build_current)
# with -ffp-contract=off. GCC fuses a·b + c into one FMA where it sees fit, and moving code
# into functions of its own can change which products it fuses: a split function then
# differs in the last bits although it computes the same expression. Without fusion every
# operation rounds as written, so that mode proves that a refactoring computes exactly what
# the code did before.
#
# Environment: MGSO_BUILD_DIR (the current build, default build/), MGSO_JOBS.
# Outputs under out/bit_equal/. Both binaries must come from the same compiler and flags
# (-march=native included): bit equality across machines is not expected.
set -euo pipefail
cd "$(dirname "$0")/.."

flags=()
suffix=
if [[ "${1:-}" == --no-fp-contract ]]; then
  flags=(-DCMAKE_CXX_FLAGS=-ffp-contract=off)
  suffix=_nofma
  shift
fi
rev=${1:-HEAD}
build_dir=${MGSO_BUILD_DIR:-build}
jobs=${MGSO_JOBS:-$(nproc)}
out=out/bit_equal
new_bin="$build_dir/bin/mgso"
[[ -n "$suffix" || -x "$new_bin" ]] ||
  { echo "check_bit_equal.sh: no $new_bin (run scripts/build.sh)" >&2; exit 1; }
commit=$(git rev-parse --verify "$rev^{commit}")

mkdir -p "$out"
worktree="$out/src_${commit:0:12}"
if [[ ! -d "$worktree" ]]; then
  git worktree add --detach "$worktree" "$commit" >/dev/null
fi
# The same relative layout as the main tree, so that ccache (CCACHE_BASEDIR) can reuse the
# objects of unchanged files.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
build_mgso() {  # build_mgso SOURCE BUILD
  cmake -S "$1" -B "$2" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMGSO_BUILD_TESTS=OFF \
    -DMGSO_BUILD_BENCHMARKS=OFF "${flags[@]}" >/dev/null
  cmake --build "$2" -j "$jobs" --target mgso >/dev/null
}
build_mgso "$worktree" "$worktree/build$suffix"
old_bin="$worktree/build$suffix/bin/mgso"
if [[ -n "$suffix" ]]; then
  build_mgso . "$out/build_current$suffix"
  new_bin="$out/build_current$suffix/bin/mgso"
fi

seq="$out/sequence"
[[ -f "$seq/synth_config.yaml" ]] ||
  "$new_bin" synth "$seq" --frames 60 --width 320 --height 240 >/dev/null 2>&1

status=0
# Trajectory files are compared by value: the timestamp column's text changed form once
# (six decimals, then the shortest decimal that reads back), the poses' did not.
normalized() {  # normalized FILE: timestamps as %.17g, everything else as written
  case "$1" in
    *.txt) awk '/^#/ {print; next} {$1 = sprintf("%.17g", $1); print}' "$1" ;;
    *) cat "$1" ;;
  esac
}
compare() {  # compare NAME FILE...
  local name=$1
  shift
  for file in "$@"; do
    if cmp -s <(normalized "$out/old_$name/$file") <(normalized "$out/new_$name/$file"); then
      echo "same       $name/$file"
    else
      echo "DIFFERENT  $name/$file"
      status=1
    fi
  done
}
for which in old new; do
  bin=$old_bin
  [[ $which == new ]] && bin=$new_bin
  rm -rf "$out/${which}_odometry" "$out/${which}_run"
  "$bin" odometry "$seq" --output "$out/${which}_odometry" --deterministic >/dev/null 2>&1
  "$bin" run "$seq" --output "$out/${which}_run" --deterministic --final-iterations 30 \
    >/dev/null 2>&1
done
echo "$rev ($commit) against the current tree ($new_bin)${suffix:+, both with -ffp-contract=off}:"
compare odometry trajectory.txt keyframes.txt points.ply
compare run trajectory.txt keyframes.txt points.ply map.ply
exit $status
