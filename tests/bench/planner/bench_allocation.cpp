// Allocation time of TSGA (Algorithm 1, with its tour solves) and NNB for 50/150/300 clusters
// and 3/5 UAVs on random planar cluster graphs. Issue targets: TSGA <= 200 ms for 300 x 5 on
// one core, NNB <= 5 ms.
//   bench_allocation --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <numeric>

#include "../../planner/allocation_test_graphs.h"
#include "gs/planner/allocation/nnb_allocator.h"
#include "gs/planner/allocation/tsga_allocator.h"

namespace gs::planner::allocation {
namespace {

ClusterGraph graphFor(int clusters, int uavs) {
  test::TestRng rng(static_cast<std::uint64_t>(clusters) * 7 + static_cast<std::uint64_t>(uavs));
  return test::randomGraph(clusters, uavs, rng, 80.0);
}

template <class A>
void run(benchmark::State& state, const A& allocator) {
  const int clusters = static_cast<int>(state.range(0)), uavs = static_cast<int>(state.range(1));
  const ClusterGraph g = graphFor(clusters, uavs);
  std::vector<int> ids(static_cast<std::size_t>(uavs));
  std::iota(ids.begin(), ids.end(), 0);
  double utility = 0.0;
  for (auto _ : state) {
    utility = allocator.allocate(g, ids).totalUtility();
    benchmark::DoNotOptimize(utility);
  }
  state.counters["utility"] = utility;
}

void BM_Tsga(benchmark::State& state) { run(state, TsgaAllocator()); }
void BM_Nnb(benchmark::State& state) { run(state, NnbAllocator()); }

BENCHMARK(BM_Tsga)->ArgsProduct({{50, 150, 300}, {1, 3, 5}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Nnb)->ArgsProduct({{50, 150, 300}, {3, 5}})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gs::planner::allocation

BENCHMARK_MAIN();
