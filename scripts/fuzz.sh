#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ (clang 14, ASan+UBSan, into build-fuzz/ or
# $GS_FUZZ_BUILD_DIR) and runs each for SECONDS (default 60) over its seed corpus
# fuzz/corpus/<name>, then prints executions and findings per harness. Exits non-zero when a
# harness crashed, hung, leaked or ran out of memory.
#   bash scripts/fuzz.sh [SECONDS] [HARNESS...]      e.g. bash scripts/fuzz.sh 20 json ply
# Environment: GS_FUZZ_RUNS=N stops each harness after N executions instead (SECONDS is then
# only an upper bound), GS_JOBS (build parallelism, default 2), GS_FUZZ_KEEP=1 keeps the
# corpus grown by earlier runs (default: start from the seeds each time).
# New inputs land in the build dir (never in the repository's corpus); crashes in
# <build>/fuzz-artifacts/<name>/, reproducible with <build>/bin/fuzz_<name> FILE.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
[ $# -gt 0 ] && shift
build="${GS_FUZZ_BUILD_DIR:-$root/build-fuzz}"
harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  harnesses=(json scenario ply tsplib map_snapshot frame_upload dds_sample)
fi

export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    -DGS_FUZZ=ON -DGS_BUILD_TESTS=OFF -DGS_WERROR=OFF >/dev/null
fi
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
cmake --build "$build" --parallel "${GS_JOBS:-2}" --target "${targets[@]}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
runs=()
[ -n "${GS_FUZZ_RUNS:-}" ] && runs=(-runs="$GS_FUZZ_RUNS")
failed=0
summary=()
for h in "${harnesses[@]}"; do
  bin="$build/bin/fuzz_$h"
  seeds="$root/fuzz/corpus/$h"
  work="$build/fuzz-corpus/$h"
  art="$build/fuzz-artifacts/$h"
  log="$build/fuzz-logs/$h.log"
  [ "${GS_FUZZ_KEEP:-0}" = 1 ] || rm -rf "$work"
  mkdir -p "$work" "$art" "$(dirname "$log")"
  rm -f "$art"/*
  dict=()
  [ -f "$root/fuzz/dict/$h.dict" ] && dict=(-dict="$root/fuzz/dict/$h.dict")
  start=$(date +%s)
  set +e
  "$bin" "$work" "$seeds" -max_total_time="$seconds" "${runs[@]}" -timeout=10 \
    -rss_limit_mb=2048 -malloc_limit_mb=1024 -print_final_stats=1 -artifact_prefix="$art/" \
    "${dict[@]}" >"$log" 2>&1
  rc=$?
  set -e
  took=$(( $(date +%s) - start ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  # crash-, leak-, timeout-, oom- files are findings; a slow-unit- file (one input over 10 s,
  # which a loaded machine can cause) is reported, not failed.
  found=$(find "$art" -type f ! -name 'slow-unit-*' | wc -l)
  slow=$(find "$art" -type f -name 'slow-unit-*' | wc -l)
  result=ok
  if [ "$rc" -ne 0 ] || [ "$found" -ne 0 ]; then
    result="FAILED (exit $rc)"
    failed=1
    echo "fuzz.sh: fuzz_$h failed; the end of its log ($log):"
    tail -40 "$log"
  fi
  summary+=("$(printf '%-14s %12s execs %6s s  %3s findings  %s slow  %s' "$h" "${execs:-?}" "$took" "$found" "$slow" "$result")")
done
echo "fuzz.sh: ${seconds} s per harness${GS_FUZZ_RUNS:+ (at most $GS_FUZZ_RUNS runs)}, ASan+UBSan"
printf '%s\n' "${summary[@]}"
exit $failed
