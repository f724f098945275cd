#!/usr/bin/env bash
# Real-time benchmark of `mgso run --realtime` (docs/system.md, "Real time"). On the default
# synthetic sequence and on a faster-motion one (the same room, twice the speed limits:
# 1.2 m/s, 80°/s), each quiet and with a competing busy process on one core, it prints one
# table: frames dropped, segments, seconds the playback clock was held for initialization,
# ATE (and the offline ATE of the same sequence, `mgso odometry --deterministic`, and their
# ratio), tracking latency p50/p95, per-thread CPU time, what the back end and the
# densification left out, load shedding, mapping iterations, PSNR of the in-stream map.
#
#   scripts/realtime_bench.sh [options] [-- extra arguments for mgso run]
#
# Options:
#   --mgso BIN              the mgso binary (default: $MGSO_BUILD_DIR/bin/mgso, build/bin/mgso)
#   --out DIR               output folder (default: out/realtime_bench)
#   --default DIR           use this dataset as the default sequence (default: generated)
#   --fast DIR              use this dataset as the faster-motion one (default: generated)
#   --final-iterations N    training iterations after the stream (default: 0, the in-stream map)
#   --loads LIST            quiet, busy or quiet,busy (default)
# The table is printed and written to OUT/table.md, with the CPU model it ran on.
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=${MGSO_BUILD_DIR:-build}
mgso="$build_dir/bin/mgso"
out=out/realtime_bench
default_seq=
fast_seq=
final_iterations=0
loads=quiet,busy
extra=()
while (($#)); do
  case "$1" in
    --mgso) mgso=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --default) default_seq=$2; shift 2 ;;
    --fast) fast_seq=$2; shift 2 ;;
    --final-iterations) final_iterations=$2; shift 2 ;;
    --loads) loads=$2; shift 2 ;;
    --help|-h) sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "realtime_bench.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done

fail() { echo "realtime_bench.sh: error: $*" >&2; exit 1; }
[[ -x "$mgso" ]] || fail "no mgso binary at $mgso (build it with scripts/build.sh, or pass --mgso BIN)"
command -v jq >/dev/null || fail "needs jq (scripts/setup.sh installs it)"
[[ "$final_iterations" =~ ^[0-9]+$ ]] || fail "--final-iterations must be a non-negative integer"
mkdir -p "$out"

if [[ -z "$default_seq" ]]; then
  default_seq="$out/seq_default"
  [[ -f "$default_seq/synth_config.yaml" ]] || "$mgso" synth "$default_seq" >/dev/null
fi
if [[ -z "$fast_seq" ]]; then
  fast_seq="$out/seq_fast"
  [[ -f "$fast_seq/synth_config.yaml" ]] ||
    "$mgso" synth "$fast_seq" --set trajectory.max_speed_m_s=1.2 \
      --set trajectory.max_angular_speed_deg_s=80 >/dev/null
fi

busy_pid=
stop_busy() {
  if [[ -n "$busy_pid" ]]; then
    kill "$busy_pid" 2>/dev/null || true
    wait "$busy_pid" 2>/dev/null || true
    busy_pid=
  fi
}
trap stop_busy EXIT

start_busy() {
  # One busy process, pinned to core 0 where taskset exists (it then competes there only).
  if command -v taskset >/dev/null; then
    taskset -c 0 sh -c 'while :; do :; done' &
  else
    sh -c 'while :; do :; done' &
  fi
  busy_pid=$!
}

cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name:[[:space:]]*//p' | head -1)
cores=$(nproc)
table="$out/table.md"
{
  echo "CPU: ${cpu:-unknown}, $cores cores; $(date -u +%Y-%m-%d); final iterations $final_iterations"
  echo
  echo "| sequence | load | dropped | segments | clock held s | ATE % of path (offline, ratio) | latency p50 / p95 ms | CPU s reader / tracking / back end / densify / mapping | demoted keyframes, skipped point traces | shedding: frames at levels 1-3 | mapping iterations | PSNR dB |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
} >"$table"

row() {  # name load metrics.json offline_ate
  local m=$3
  jq -r --arg name "$1" --arg load "$2" --arg offline "$4" '
    def f(n): if . == null then "-" else (. * pow(10; n) | round / pow(10; n) | tostring) end;
    "| \($name) | \($load) | \(.dropped_frames) / \(.frames) (\((.dropped_frames / .frames * 100) | f(1)) %) | \(.segments) | \(.playback.clock_held_s // 0 | f(1)) | \(.ate_percent_of_path | f(3)) (\($offline), \(if ($offline | tonumber? // 0) > 0 then (.ate_percent_of_path / ($offline | tonumber) | f(2)) else "-" end)x) | \(.tracking_latency_ms.p50 | f(1)) / \(.tracking_latency_ms.p95 | f(1)) | \(.thread_cpu_s.reader | f(1)) / \(.thread_cpu_s.tracking | f(1)) / \(.thread_cpu_s.back_end | f(1)) / \(.thread_cpu_s.densify // 0 | f(1)) / \(.thread_cpu_s.mapping | f(1)) | \(.load_shedding.back_end.demoted_keyframes), \(.load_shedding.back_end.skipped_point_traces // 0) | \(.load_shedding.frames_at_level[1]), \(.load_shedding.frames_at_level[2]), \(.load_shedding.frames_at_level[3]) | \(.mapping_iterations) | \(.psnr_db | f(2)) |"
  ' "$m"
}

for name in default fast; do
  seq=$default_seq
  [[ "$name" == fast ]] && seq=$fast_seq
  echo "== $name: offline (mgso odometry --deterministic)" >&2
  "$mgso" odometry "$seq" --output "$out/${name}_offline" --deterministic >/dev/null
  offline=$(jq -r '.ate_percent_of_path // empty | . * 1000 | round / 1000 | tostring' \
    "$out/${name}_offline/metrics.json")
  for load in ${loads//,/ }; do
    [[ "$load" == quiet || "$load" == busy ]] || fail "--loads takes quiet and busy, got $load"
    echo "== $name: real time, $load" >&2
    [[ "$load" == busy ]] && start_busy
    "$mgso" run "$seq" --output "$out/${name}_$load" --realtime \
      --final-iterations "$final_iterations" "${extra[@]}" >/dev/null
    stop_busy
    row "$name" "$load" "$out/${name}_$load/metrics.json" "${offline:--}" >>"$table"
  done
done
cat "$table"
