#!/usr/bin/env bash
# Runs the whole MGSO pipeline on a list of sequences and prints one table like the paper's
# (per sequence: PSNR, SSIM, LPIPS, ATE, map MB, fps), docs/eval.md.
#
#   scripts/bench_sequences.sh [options] [DATASET...] [-- extra arguments for the command]
#
# Without DATASET, the synthetic sequences (room and office) are generated first. For each
# dataset: `mgso run DATASET --output OUT/runs/NAME [extra]`, then `mgso eval report` on the
# run folder (the render protocol on every --every-th frame, ATE against the ground truth),
# and at the end `mgso eval table` over all runs (also written to OUT/table.md).
#
# Options:
#   --mgso BIN        the mgso binary (default: $MGSO_BUILD_DIR/bin/mgso, build/bin/mgso)
#   --command CMD     the pipeline command (default: run; `odometry` gives trajectory-only rows)
#   --out DIR         output folder (default: out/bench)
#   --frames N        frames of each synthetic sequence (default: 300)
#   --size WxH        size of the synthetic sequences (default: 640x480)
#   --lpips FILE      LPIPS weight file (docs/eval.md); without it LPIPS is '-'
#   --every N         evaluate frames with index % N == 0 (default: 5, the paper's protocol)
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=${MGSO_BUILD_DIR:-build}
mgso="$build_dir/bin/mgso"
command=run
out=out/bench
frames=300
size=640x480
lpips=
every=5
datasets=()
extra=()
while (($#)); do
  case "$1" in
    --mgso) mgso=$2; shift 2 ;;
    --command) command=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --lpips) lpips=$2; shift 2 ;;
    --every) every=$2; shift 2 ;;
    --help|-h) sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; extra=("$@"); break ;;
    -*) echo "bench_sequences.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) datasets+=("$1"); shift ;;
  esac
done

fail() { echo "bench_sequences.sh: error: $*" >&2; exit 1; }

[[ -x "$mgso" ]] || fail "no mgso binary at $mgso (build it with scripts/build.sh, or pass --mgso BIN)"
# `mgso --help` lists the subcommands, one per line, indented.
has_command() { "$mgso" --help 2>/dev/null | grep -qE "^[[:space:]]+$1([[:space:]]|$)"; }
has_command "$command" ||
  fail "this mgso ($mgso) has no '$command' command; build a version that has it, or pass --command"
has_command eval || fail "this mgso ($mgso) has no 'eval' command"
[[ -z "$lpips" || -f "$lpips" ]] || fail "no LPIPS weight file $lpips"
[[ "$size" =~ ^([0-9]+)x([0-9]+)$ ]] || fail "--size must be WxH, got $size"
width=${BASH_REMATCH[1]}
height=${BASH_REMATCH[2]}

mkdir -p "$out/runs"
if ((${#datasets[@]} == 0)); then
  for scene in room office; do
    dir="$out/data/$scene"
    if [[ ! -f "$dir/rgb.txt" ]]; then
      echo "== synthesizing $scene ($frames frames, ${width}x$height)"
      "$mgso" synth "$dir" --scene "$scene" --frames "$frames" --width "$width" --height "$height" > /dev/null
    fi
    datasets+=("$dir")
  done
fi

runs=()
for dataset in "${datasets[@]}"; do
  [[ -e "$dataset" ]] || fail "no dataset $dataset"
  name=$(basename "${dataset%/}")
  run_dir="$out/runs/$name"
  echo "== $command $dataset -> $run_dir"
  "$mgso" "$command" "$dataset" --output "$run_dir" "${extra[@]}" ||
    fail "mgso $command failed on $dataset"
  report_args=(--dataset "$dataset" --every "$every")
  [[ -n "$lpips" ]] && report_args+=(--lpips "$lpips")
  echo "== eval report $run_dir"
  "$mgso" eval report "$run_dir" "${report_args[@]}" > /dev/null || fail "mgso eval report failed on $run_dir"
  runs+=("$run_dir")
done

echo
"$mgso" eval table "${runs[@]}" | tee "$out/table.md"
echo "(ATE after Sim3 alignment per segment; map MB = 10^6 bytes of map.ply; reports in $out/runs/*/report/)"
