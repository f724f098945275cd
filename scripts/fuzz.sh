#!/usr/bin/env bash
# Fuzzes every parser a user's file reaches (fuzz/fuzz_targets.h) with libFuzzer,
# AddressSanitizer and UBSan: builds the fuzz executables with clang into build-fuzz/
# (MGSO_FUZZ=ON; only the libraries the targets need), then runs each target for SECONDS
# (default 60) from the committed seeds (fuzz/corpus/<target>/, fuzz/regressions/<target>/).
# New inputs that reach new code go to build-fuzz/corpus/<target>/, crashing, hanging or
# leaking ones to build-fuzz/crashes/<target>/; each run's log is build-fuzz/logs/<target>.log.
# Exits non-zero if any target crashed. docs/reliability.md, "Fuzzing".
#
#   scripts/fuzz.sh [SECONDS]
#   MGSO_FUZZ_TARGETS="splat_ply zip_archive" scripts/fuzz.sh 600   # only these
#
# A crash input is replayed with build-fuzz/bin/mgso_fuzz_<target> FILE; once fixed, copy it
# to fuzz/regressions/<target>/ so that the normal test suite (mgso_fuzz_test) keeps it fixed.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-60}
BUILD_DIR=${MGSO_FUZZ_BUILD_DIR:-build-fuzz}
JOBS=${MGSO_JOBS:-$(nproc)}
ALL_TARGETS=(camera_txt euroc_sensor euroc_csv tum_list replica_traj trajectory dso_times
  splat_ply point_cloud_ply config_yaml option_override zip_archive image_decode)
read -r -a TARGETS <<<"${MGSO_FUZZ_TARGETS:-${ALL_TARGETS[*]}}"

cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMGSO_FUZZ=ON -DMGSO_BUILD_TESTS=OFF \
  -DMGSO_BUILD_BENCHMARKS=OFF >/dev/null
FUZZ_EXECUTABLES=()
for target in "${TARGETS[@]}"; do FUZZ_EXECUTABLES+=(--target "mgso_fuzz_$target"); done
cmake --build "$BUILD_DIR" -j"$JOBS" "${FUZZ_EXECUTABLES[@]}"

# Leaks are failures too (suppressions: third-party code only, tests/lsan.supp).
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0"
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export OPENCV_FOR_THREADS_NUM=1
failed=()
printf '%-16s %8s %12s %8s %8s %s\n' target seconds executions corpus crashes result
for target in "${TARGETS[@]}"; do
  corpus="$BUILD_DIR/corpus/$target"
  crashes="$BUILD_DIR/crashes/$target"
  log="$BUILD_DIR/logs/$target.log"
  mkdir -p "$corpus" "$crashes" "$(dirname "$log")" "fuzz/regressions/$target"
  start=$(date +%s)
  rc=0
  # -timeout: seconds per input before it counts as a hang; -rss_limit_mb also caps any
  # single allocation (libFuzzer's malloc limit), so a size read from a header that is
  # trusted shows as a crash.
  "$BUILD_DIR/bin/mgso_fuzz_$target" "$corpus" "fuzz/corpus/$target" \
    "fuzz/regressions/$target" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 \
    -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$crashes/" >"$log" 2>&1 || rc=$?
  elapsed=$(($(date +%s) - start))
  executions=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  corpus_size=$(find "$corpus" "fuzz/corpus/$target" "fuzz/regressions/$target" -type f | wc -l)
  crash_count=$(find "$crashes" -type f | wc -l)
  result=ok
  if [[ $rc -ne 0 ]]; then
    result="FAILED (exit $rc, see $log)"
    failed+=("$target")
  fi
  printf '%-16s %8s %12s %8s %8s %s\n' "$target" "$elapsed" "${executions:-?}" "$corpus_size" \
    "$crash_count" "$result"
done
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz: crashes in: ${failed[*]} (inputs under $BUILD_DIR/crashes/)" >&2
  exit 1
fi
echo "fuzz: no crashes"
