#!/usr/bin/env bash
# Builds the benchmarks in Release, runs them and writes docs/BENCHMARKS.md from what they print
# (their `BENCH {json}` lines and Google Benchmark's JSON): no figure in that file is typed by
# hand. Raw output stays in $GS_BUILD_DIR/bench/ (build/bench/ by default).
#
#   bash scripts/bench.sh            # about 10 min on 2 shared cores
#   GS_BENCH_REPS=3 bash scripts/bench.sh
#
# GS_BENCH_REPS   passes / repetitions / rounds per benchmark (5); medians are over these
# GS_BENCH_FRAMES frames per bench_mapping pass (8)
# GS_TSPLIB_DIR   directory of TSPLIB .tsp files (berlin52.tsp, kroA100.tsp, pr1002.tsp, ...;
#                 third-party data, not in the repository); without it the gaps are not measured
# GS_SCENE_DIR    the paper's meshes (default ../shared/scenes); bench_sim_clients falls back to
#                 its built-in power plant without them and says so
# GS_BENCH_ONLY   space-separated subset of the benchmark names below, to rerun a few (the
#                 others' results are then taken from the last run's raw output)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${GS_BUILD_DIR:-$root/build}"
raw="$build/bench"
reps="${GS_BENCH_REPS:-5}"
frames="${GS_BENCH_FRAMES:-8}"
out="$root/docs/BENCHMARKS.md"
all=(bench_mapping bench_hit_layer bench_round bench_planning_scale bench_tsp bench_allocation bench_protocol
  bench_frame_journal bench_sim_clients bench_dds_security)
read -r -a only <<<"${GS_BENCH_ONLY:-${all[*]}}"
command -v jq >/dev/null || { echo "bench.sh: needs jq (scripts/install-deps.sh installs it)" >&2; exit 2; }

GS_BUILD_TYPE=Release bash "$root/scripts/build.sh" --target "${all[@]}"
mkdir -p "$raw"
# The commit the binaries were built from, for the file's header.
commit=$(git -C "$root" rev-parse --short=12 HEAD)
if [ -n "$(git -C "$root" status --porcelain -- . ':!docs/BENCHMARKS.md')" ]; then
  commit="$commit (with uncommitted changes)"
fi
echo "$commit" >"$raw/commit"
scene_dir="${GS_SCENE_DIR:-$root/../shared/scenes}"
export GS_SCENE_DIR="$scene_dir"

# Google Benchmark binaries: medians of $reps repetitions, as JSON beside the console text.
gbench=(--benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true
  --benchmark_out_format=json)

run() {  # name, arguments...: stdout+stderr to $raw/name.txt, exit status to $raw/name.rc
  local name=$1
  shift
  local start=$SECONDS
  echo "bench.sh: $name $*" >&2
  local rc=0
  "$build/bin/$name" "$@" >"$raw/$name.txt" 2>&1 || rc=$?
  echo "$rc" >"$raw/$name.rc"
  echo "$((SECONDS - start))" >"$raw/$name.seconds"
  echo "bench.sh: $name done in $((SECONDS - start)) s (exit $rc)" >&2
}

for name in "${only[@]}"; do
  case "$name" in
    bench_mapping) run bench_mapping --frames "$frames" --passes "$reps" ;;
    bench_hit_layer) run bench_hit_layer "$reps" ;;
    bench_round) run bench_round "$reps" ;;
    bench_planning_scale) run bench_planning_scale "$reps" 4 ;;
    bench_tsp)
      tsp_args=()
      [ -n "${GS_TSPLIB_DIR:-}" ] && tsp_args=(--tsplib "$GS_TSPLIB_DIR")
      run bench_tsp "${tsp_args[@]}" --seeds "$reps" "${gbench[@]}" \
        --benchmark_out="$raw/bench_tsp.json"
      ;;
    bench_allocation | bench_protocol | bench_frame_journal | bench_sim_clients)
      run "$name" "${gbench[@]}" --benchmark_out="$raw/$name.json"
      ;;
    bench_dds_security) run bench_dds_security --rounds "$reps" ;;
    *) echo "bench.sh: unknown benchmark $name" >&2; exit 2 ;;
  esac
done

bash "$root/scripts/bench_render.sh" "$raw" "$reps" >"$raw/BENCHMARKS.md"
cp "$raw/BENCHMARKS.md" "$out"
echo "bench.sh: wrote $out" >&2
