#!/usr/bin/env bash
# The sanitizer stages of CI (.ci/run calls this after scripts/test.sh), each in its own build
# dir beside build/:
#   asan  build-asan/  GS_SANITIZE (ASan+UBSan, gcc): every unit test and the chaos-free
#                      integration tests (ctest -L unit; -L integration -LE 'chaos|browser')
#   tsan  build-tsan/  GS_TSAN (ThreadSanitizer, gcc): the server's tests (tests/server, the
#                      REST load test included) and the fleet and REST integration tests
#                      (test_gsd_fleet, test_gsd_rest, test_ros2_wire), gsd and uav-sim under TSan;
#                      any race report, from a test or from a gsd/uav-sim it started, fails it
#   fuzz  build-fuzz/  every libFuzzer harness for GS_FUZZ_SECONDS (20) over its corpus
# Usage: bash scripts/sanitize.sh [asan|tsan|fuzz]...   (default: all three, in that order)
# Prints the wall time of each stage. GS_JOBS (default 2) bounds build parallelism.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
stages=("$@")
[ ${#stages[@]} -eq 0 ] && stages=(asan tsan fuzz)
jobs="${GS_JOBS:-2}"
# Object files do not depend on where the clone is: let ccache share them between clones.
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1
# Release optimisation with line tables, so reports name lines. Warnings are not errors here:
# build/ enforces them, and the sanitizers make gcc warn falsely (-Wstringop-overflow under
# -fsanitize=thread in planner/src/tsp/atsp.cpp).
flags="-O2 -g1 -DNDEBUG"

configure() {  # configure DIR ARGS...
  local dir="$1"
  shift
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    cmake -S "$root" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      "-DCMAKE_CXX_FLAGS_RELEASE=$flags" "-DCMAKE_C_FLAGS_RELEASE=$flags" \
      -DGS_BUILD_BENCHMARKS=OFF -DGS_WERROR=OFF "$@" >/dev/null
  fi
}

asan_stage() {
  local b="${GS_ASAN_BUILD_DIR:-$root/build-asan}"
  configure "$b" -DGS_SANITIZE=ON
  cmake --build "$b" --parallel "$jobs"
  # Leaks fail a test too; UBSan stops at its first report (gcc builds recover otherwise).
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:detect_stack_use_after_return=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  # Unit tests two at a time; the integration tests (real gsd / uav-sim processes with DDS
  # liveliness leases, slower under ASan) one at a time, and a failed one once more: a lease
  # lost to a process ~3x slower is not a memory error (an ASan report fails both runs, its
  # process exits 1 either way).
  (cd "$b" && ctest --output-on-failure --parallel "${GS_TEST_JOBS:-2}" -L unit ${GS_CTEST_ARGS:-})
  (cd "$b" && ctest --output-on-failure --parallel 1 --repeat until-pass:2 \
    -L integration -LE 'chaos|browser' ${GS_CTEST_ARGS:-})
  unset ASAN_OPTIONS UBSAN_OPTIONS
}

# The TSan stage runs its test binaries directly (not through ctest, whose test discovery would
# want every test binary of the tree built): tests/server's, then three integration tests.
tsan_tests=(test_event_bus test_uav_registry test_fleet_registry test_fleet_separation
            test_mission_clock test_map_pipeline test_frame_upload test_map_config
            test_http_api test_http_load test_gsd_fleet test_gsd_rest test_ros2_wire)

run_tsan_test() {  # run_tsan_test BUILD_DIR TEST LOG
  (cd "$1" && env GS_BIN_DIR="$1/bin" GS_SOURCE_DIR="$root" \
    GS_SCENE_DIR="$root/../shared/scenes" timeout 1800 "$1/bin/$2" >"$3" 2>&1)
}

tsan_stage() {
  local b="${GS_TSAN_BUILD_DIR:-$root/build-tsan}"
  configure "$b" -DGS_TSAN=ON
  cmake --build "$b" --parallel "$jobs" --target gsd uav-sim "${tsan_tests[@]}"
  local reports="$b/tsan-reports"
  rm -rf "$reports"
  mkdir -p "$reports"
  # Every process (tests, and the gsd / uav-sim they start) writes its reports to a file of
  # its own; exit code 66 on a report. Suppressions: scripts/tsan.supp (third-party only).
  export TSAN_OPTIONS="log_path=$reports/tsan:second_deadlock_stack=1:history_size=4:suppressions=$root/scripts/tsan.supp"
  local passed=0 failed=0 names=()
  for t in "${tsan_tests[@]}"; do
    local log="$reports/$t.log"
    local start
    start=$(date +%s)
    local before
    before=$(find "$reports" -name 'tsan.*' -type f | wc -l)
    if run_tsan_test "$b" "$t" "$log"; then
      passed=$((passed + 1))
      echo "tsan: $t passed ($(( $(date +%s) - start )) s)"
    elif [ "$(find "$reports" -name 'tsan.*' -type f | wc -l)" -eq "$before" ] &&
         { echo "tsan: $t failed without a TSan report (timing under TSan?); once more:";
           tail -15 "$log"; run_tsan_test "$b" "$t" "$log"; }; then
      # The fleet tests race DDS liveliness leases (3 s) against a process ~10x slower under
      # TSan on a loaded machine: one retry for a failure that TSan did not cause. A race
      # report fails the stage all the same (counted below).
      passed=$((passed + 1))
      echo "tsan: $t passed on its second run ($(( $(date +%s) - start )) s)"
    else
      failed=$((failed + 1))
      names+=("$t")
      echo "tsan: $t FAILED ($(( $(date +%s) - start )) s); the end of its output:"
      tail -30 "$log"
    fi
  done
  unset TSAN_OPTIONS
  local found
  found=$(find "$reports" -name 'tsan.*' -type f | wc -l)
  if [ "$found" -ne 0 ]; then
    echo "tsan: $found process(es) reported data races or other TSan errors:"
    for f in "$reports"/tsan.*; do
      echo "== $f"
      head -60 "$f"
    done
  fi
  echo "tsan: $passed passed, $failed failed"
  [ "$failed" -eq 0 ] && [ "$found" -eq 0 ]
}

fuzz_stage() {
  GS_FUZZ_BUILD_DIR="${GS_FUZZ_BUILD_DIR:-$root/build-fuzz}" GS_JOBS="$jobs" \
    bash "$root/scripts/fuzz.sh" "${GS_FUZZ_SECONDS:-20}"
}

times=()
for s in "${stages[@]}"; do
  start=$(date +%s)
  echo "sanitize.sh: stage $s"
  case "$s" in
    asan) asan_stage ;;
    tsan) tsan_stage ;;
    fuzz) fuzz_stage ;;
    *) echo "sanitize.sh: unknown stage '$s' (asan, tsan, fuzz)" >&2; exit 2 ;;
  esac
  times+=("$s $(( $(date +%s) - start )) s")
done
echo "sanitize.sh: wall time per stage: ${times[*]}"
