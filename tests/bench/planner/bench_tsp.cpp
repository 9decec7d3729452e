// Solver quality and time: our iterated local search (2-opt, Or-opt and or-3opt moves with
// double-bridge kicks) vs the 2-opt-only baseline (same neighbour lists, same start tour).
//
// 1. TSPLIB instances with published optima (the table in tsplib_gaps.cpp), read from a directory
// given
//    by --tsplib DIR or GS_TSPLIB_DIR (the files are third-party data and not in the
//    repository; a missing one is skipped with a message): the gap to the optimum, median,
//    best and worst over --seeds N seeds, and the median time of one solve.
// 2. Random Euclidean instances and ATSPs through the 2n-node transform (Google Benchmark):
//    `cost`, `ratio_vs_2opt` (ours / baseline, measured in this run) and `gap_vs_best10`
//    (ours / best of 10 long runs - 1) for the Euclidean sizes.
//   bench_tsp --tsplib DIR --seeds 5 --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true   (one command line)
// --tsplib-only skips part 2. Part 1 also prints one `BENCH {json}` line per instance, which
// scripts/bench.sh turns into docs/BENCHMARKS.md.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "../../planner/exact_solvers.h"
#include "gs/planner/tsp/atsp.h"
#include "gs/planner/tsp/local_search.h"
#include "gs/planner/tsp/tsplib.h"
#include "tsplib_gaps.h"

namespace gs::planner::tsp {
namespace {

const CostMatrix& euclidean(int n) {
  static std::map<int, CostMatrix> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    test::TestRng rng(static_cast<std::uint64_t>(n) * 31 + 1);
    it = cache.emplace(n, test::randomEuclidean(n, rng, 10000.0)).first;
  }
  return it->second;
}

// Asymmetric: Euclidean plus a random one-way surcharge (like paths with wind or slopes).
const CostMatrix& asymmetric(int n) {
  static std::map<int, CostMatrix> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    test::TestRng rng(static_cast<std::uint64_t>(n) * 17 + 5);
    CostMatrix c = test::randomEuclidean(n, rng, 10000.0);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (i != j) c(i, j) += rng.below(2000);
    it = cache.emplace(n, std::move(c)).first;
  }
  return it->second;
}

SolverConfig ilsConfig(int n) {
  SolverConfig c;
  c.max_kicks = n;  // budget proportional to size
  return c;
}

double bestOfTenLongRuns(int n) {
  static std::map<int, double> cache;
  if (auto it = cache.find(n); it != cache.end()) return it->second;
  const SymmetricInstance inst = SymmetricInstance::dense(euclidean(n));
  double best = 1e300;
  for (std::uint64_t seed = 100; seed < 110; ++seed) {
    SolverConfig c;
    c.max_kicks = 20 * n;
    c.seed = seed;
    best = std::min(best, solveSymmetric(inst, c).cost);
  }
  return cache[n] = best;
}

void BM_EuclideanIls(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const SymmetricInstance inst = SymmetricInstance::dense(euclidean(n));
  const double baseline = twoOptOnly(inst).cost;
  const double reference = bestOfTenLongRuns(n);
  double cost = 0.0;
  for (auto _ : state) {
    cost = solveSymmetric(inst, ilsConfig(n)).cost;
    benchmark::DoNotOptimize(cost);
  }
  state.counters["cost"] = cost;
  state.counters["ratio_vs_2opt"] = cost / baseline;
  state.counters["gap_vs_best10"] = cost / reference - 1.0;
}

void BM_EuclideanTwoOpt(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const SymmetricInstance inst = SymmetricInstance::dense(euclidean(n));
  double cost = 0.0;
  for (auto _ : state) {
    cost = twoOptOnly(inst).cost;
    benchmark::DoNotOptimize(cost);
  }
  state.counters["cost"] = cost;
  state.counters["gap_vs_best10"] = cost / bestOfTenLongRuns(n) - 1.0;
}

void BM_AtspIls(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const CostMatrix& c = asymmetric(n);
  const SymmetricInstance jv = SymmetricInstance::jonkerVolgenant(c);
  const std::vector<int> nn = nearestNeighbourPath(c, 0);
  const Tour two_opt = twoOptOnly(jv, encodeJonkerVolgenant(nn, n));
  const double baseline = two_opt.cost + n * jv.penalty();
  double cost = 0.0;
  for (auto _ : state) {
    cost = solveAtsp(c, ilsConfig(n), nn).cost;
    benchmark::DoNotOptimize(cost);
  }
  state.counters["cost"] = cost;
  state.counters["ratio_vs_2opt"] = cost / baseline;
  state.counters["ratio_vs_nn"] = cost / cycleCost(c, nn);
}

void BM_AtspTwoOpt(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const CostMatrix& c = asymmetric(n);
  const SymmetricInstance jv = SymmetricInstance::jonkerVolgenant(c);
  const std::vector<int> start = encodeJonkerVolgenant(nearestNeighbourPath(c, 0), n);
  double cost = 0.0;
  for (auto _ : state) {
    cost = twoOptOnly(jv, start).cost + n * jv.penalty();
    benchmark::DoNotOptimize(cost);
  }
  state.counters["cost"] = cost;
}

BENCHMARK(BM_EuclideanIls)->Arg(100)->Arg(300)->Arg(500)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EuclideanTwoOpt)
    ->Arg(100)
    ->Arg(300)
    ->Arg(500)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AtspIls)->Arg(50)->Arg(100)->Arg(300)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AtspTwoOpt)->Arg(50)->Arg(100)->Arg(300)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gs::planner::tsp

int main(int argc, char** argv) {
  std::string dir;
  if (const char* env = std::getenv("GS_TSPLIB_DIR")) dir = env;
  int seeds = 5;
  bool tsplib_only = false;
  // Our flags are taken out before Google Benchmark sees the rest (it rejects unknown ones).
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--tsplib" && i + 1 < argc) {
      dir = argv[++i];
    } else if (a.rfind("--tsplib=", 0) == 0) {
      dir = a.substr(9);
    } else if (a == "--seeds" && i + 1 < argc) {
      seeds = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--tsplib-only") {
      tsplib_only = true;
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (dir.empty()) {
    std::printf(
        "bench_tsp: no TSPLIB directory (--tsplib DIR or GS_TSPLIB_DIR): the gaps to "
        "published optima are not measured\n");
  } else {
    gs::planner::tsp::bench::runTsplib(dir, seeds);
  }
  if (tsplib_only) return 0;
  int rest_argc = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_argc, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
