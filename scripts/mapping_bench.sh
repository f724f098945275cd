#!/usr/bin/env bash
# Mapping benchmark (docs/mapping.md, "Online map quality"): how good a map `mgso run
# --realtime` makes from the CPU time a stream leaves it, and how fast the final iterations
# refine it. For each sequence (the default room, the office, the room with exposure
# changes in the DSO layout) and each binary (this tree's and, with --baseline, a revision's
# built in a worktree, so that both are measured in one run on the same machine) it runs
#   1. `mgso run --realtime --final-iterations 0`: the in-stream map (online iterations per
#      second, PSNR, SSIM, Gaussians, MB, dropped frames);
#   2. `mgso run --realtime --final-iterations N`: the refined map and the wall time of its
#      N final iterations;
#   3. `mgso train` on the ground-truth poses with as many iterations as run 2 made in all:
#      what the same training budget gives offline (held-out PSNR, every 8th frame).
# Prints a Markdown table and writes it to OUT/table.md with the CPU model it ran on.
#
#   scripts/mapping_bench.sh [options] [-- extra arguments for both mgso run]
#
# Options:
#   --mgso BIN              the mgso binary (default: $MGSO_BUILD_DIR/bin/mgso, build/bin/mgso)
#   --baseline REV          also measure REV's mgso, built in out/bit_equal/src_<commit>/build
#                           (the worktree scripts/check_bit_equal.sh uses)
#   --out DIR               output folder (default: out/mapping_bench)
#   --sequences LIST        default,office,exposure (default: all three)
#   --final-iterations N    final iterations of run 2 (default: 1000)
#   --no-train              skip the offline `mgso train` column
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=${MGSO_BUILD_DIR:-build}
mgso="$build_dir/bin/mgso"
baseline=
out=out/mapping_bench
sequences=default,office,exposure
final_iterations=1000
train=1
extra=()
while (($#)); do
  case "$1" in
    --mgso) mgso=$2; shift 2 ;;
    --baseline) baseline=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --sequences) sequences=$2; shift 2 ;;
    --final-iterations) final_iterations=$2; shift 2 ;;
    --no-train) train=0; shift ;;
    --help|-h) sed -n '2,23p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "mapping_bench.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done

fail() { echo "mapping_bench.sh: error: $*" >&2; exit 1; }
[[ -x "$mgso" ]] || fail "no mgso binary at $mgso (build it with scripts/build.sh, or pass --mgso BIN)"
command -v jq >/dev/null || fail "needs jq (scripts/setup.sh installs it)"
[[ "$final_iterations" =~ ^[0-9]+$ ]] || fail "--final-iterations must be a non-negative integer"
mkdir -p "$out"

# Binaries: label and path.
labels=(current)
binaries=("$mgso")
if [[ -n "$baseline" ]]; then
  commit=$(git rev-parse --verify "$baseline^{commit}") || fail "no revision $baseline"
  worktree="out/bit_equal/src_${commit:0:12}"
  [[ -d "$worktree" ]] || git worktree add --detach "$worktree" "$commit" >/dev/null
  echo "mapping_bench.sh: building $baseline's mgso in $worktree/build" >&2
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
  cmake -S "$worktree" -B "$worktree/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DMGSO_BUILD_TESTS=OFF -DMGSO_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$worktree/build" -j "$(nproc)" --target mgso >/dev/null
  labels+=("${baseline} (${commit:0:7})")
  binaries+=("$worktree/build/bin/mgso")
fi

sequence_dir() {  # sequence_dir NAME: generated on first use with the current binary
  local name=$1 dir="$out/seq_$1"
  if [[ ! -f "$dir/synth_config.yaml" ]]; then
    case "$name" in
      default) "$mgso" synth "$dir" >/dev/null ;;
      office) "$mgso" synth "$dir" --scene office >/dev/null ;;
      exposure) "$mgso" synth "$dir" --format dso --exposure-changes >/dev/null ;;
      *) fail "unknown sequence $name (default, office, exposure)" ;;
    esac
  fi
  echo "$dir"
}

metric() { jq -r "$2 // \"-\"" "$1/metrics.json"; }
fixed() { [[ "$1" == - || "$1" == null ]] && echo - || printf "%.${2}f" "$1"; }
# The final iterations' wall time; a tree older than thread_cpu_s (before 533b95c) gives the
# run's wall time after the stream instead (the final iterations and the last event dispatch:
# about 0.1 s more).
final_wall() {
  jq -r '.thread_cpu_s.final_iterations_wall // (if .wall_s and .stream_s then .wall_s - .stream_s else "-" end)' \
    "$1/metrics.json"
}

cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name:[[:space:]]*//p' | head -1)
table="$out/table.md"
{
  echo "CPU: ${cpu:-unknown}, $(nproc) cores; $(date -u +%Y-%m-%d); final iterations: $final_iterations"
  echo
  echo "| sequence | binary | online it/s | in-stream PSNR | SSIM | Gaussians | MB | dropped | PSNR after final | SSIM | Gaussians | MB | final iterations wall s | offline train PSNR (held out) |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
} >"$table"

IFS=, read -ra names <<<"$sequences"
for name in "${names[@]}"; do
  seq=$(sequence_dir "$name")
  for b in "${!binaries[@]}"; do
    bin=${binaries[$b]}
    tag="$name.$b"
    echo "mapping_bench.sh: $name with ${labels[$b]}" >&2
    "$bin" run "$seq" --output "$out/$tag.stream" --realtime --final-iterations 0 "${extra[@]}" \
      >"$out/$tag.stream.log" 2>&1 || fail "mgso run failed, see $out/$tag.stream.log"
    "$bin" run "$seq" --output "$out/$tag.final" --realtime --final-iterations "$final_iterations" \
      "${extra[@]}" >"$out/$tag.final.log" 2>&1 || fail "mgso run failed, see $out/$tag.final.log"
    s="$out/$tag.stream" f="$out/$tag.final"
    train_psnr=-
    if ((train)); then
      iterations=$(metric "$f" .mapping_iterations)
      "$bin" train "$seq" --output "$out/$tag.train" --iterations "$iterations" \
        >"$out/$tag.train.log" 2>&1 || fail "mgso train failed, see $out/$tag.train.log"
      train_psnr=$(fixed "$(metric "$out/$tag.train" .psnr)" 2)
    fi
    printf '| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n' \
      "$name" "${labels[$b]}" \
      "$(fixed "$(metric "$s" .mapping_iterations_per_s)" 1)" \
      "$(fixed "$(metric "$s" .psnr_db)" 2)" "$(fixed "$(metric "$s" .ssim)" 3)" \
      "$(metric "$s" .num_gaussians)" "$(fixed "$(metric "$s" .map_mb)" 2)" \
      "$(metric "$s" .dropped_frames)" \
      "$(fixed "$(metric "$f" .psnr_db)" 2)" "$(fixed "$(metric "$f" .ssim)" 3)" \
      "$(metric "$f" .num_gaussians)" "$(fixed "$(metric "$f" .map_mb)" 2)" \
      "$(fixed "$(final_wall "$f")" 1)" \
      "$train_psnr" >>"$table"
  done
done
cat "$table"
