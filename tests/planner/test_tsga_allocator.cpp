#include "gs/planner/allocation/tsga_allocator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <numeric>
#include <thread>
#include <vector>

#include "allocation_test_graphs.h"
#include "gs/planner/tsp/atsp.h"

namespace gs::planner::allocation {
namespace {

void expectDisjointAndComplete(const Allocation& a, int clusters,
                               const std::vector<int>& excluded = {}) {
  std::vector<int> count(static_cast<std::size_t>(clusters), 0);
  for (const auto& as : a.assignments)
    for (int v : as.clusters) ++count[static_cast<std::size_t>(v)];
  for (int v = 0; v < clusters; ++v) {
    const bool ex = std::find(excluded.begin(), excluded.end(), v) != excluded.end();
    EXPECT_EQ(count[static_cast<std::size_t>(v)], ex ? 0 : 1) << "cluster " << v;
  }
}

double bruteForceSingleUav(const ClusterGraph& g, int uav) {
  std::vector<int> perm(static_cast<std::size_t>(g.num_clusters));
  std::iota(perm.begin(), perm.end(), 0);
  double best = 0.0;
  do best = std::max(best, sequenceUtility(g, uav, perm));
  while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

TEST(TsgaAllocator, TwoFarGroupsAndTwoUavsInBetweenGetOneGroupEach) {
  // Group A around x = -40, group B around x = +40; UAV 0 at x = -5, UAV 1 at x = +5.
  std::vector<test::Point> clusters;
  std::vector<double> gains, intra;
  for (int i = 0; i < 6; ++i) {
    clusters.emplace_back(-40.0 + (i % 3) * 2.0, (i / 3) * 2.0);
    clusters.emplace_back(40.0 + (i % 3) * 2.0, (i / 3) * 2.0);
    gains.push_back(0.05 + 0.01 * i);
    gains.push_back(0.05 + 0.01 * i);
    intra.push_back(1.0);
    intra.push_back(1.0);
  }
  auto g = test::planarGraph(clusters, {{-5, 0}, {5, 0}}, gains, intra);
  g.lambda_tc = 0.1;
  const Allocation a = TsgaAllocator().allocate(g, std::vector<int>{0, 1});
  expectDisjointAndComplete(a, g.num_clusters);
  for (int v : a.assignments[0].clusters) EXPECT_LT(clusters[v].first, 0.0) << v;
  for (int v : a.assignments[1].clusters) EXPECT_GT(clusters[v].first, 0.0) << v;
  EXPECT_EQ(a.assignments[0].clusters.size(), 6u);
  EXPECT_EQ(a.assignments[1].clusters.size(), 6u);
}

TEST(TsgaAllocator, DisjointCompleteAndUtilitiesConsistentOnRandomGraphs) {
  for (int seed = 0; seed < 10; ++seed) {
    test::TestRng rng(static_cast<std::uint64_t>(seed) + 900);
    const int m = 10 + 7 * seed, n = 1 + seed % 5;
    const ClusterGraph g = test::randomGraph(m, n, rng);
    std::vector<int> uavs(static_cast<std::size_t>(n));
    std::iota(uavs.begin(), uavs.end(), 0);
    const std::vector<int> excluded{1, m - 1};
    const Allocation a = TsgaAllocator().allocate(g, uavs, excluded);
    ASSERT_EQ(a.assignments.size(), uavs.size());
    expectDisjointAndComplete(a, m, excluded);
    for (const auto& as : a.assignments)
      EXPECT_NEAR(as.utility, sequenceUtility(g, as.uav, as.clusters), 1e-12);
  }
}

TEST(TsgaAllocator, SingleUavEqualsMaxAtspOfAllClusters) {
  for (int seed = 0; seed < 15; ++seed) {
    test::TestRng rng(static_cast<std::uint64_t>(seed) + 77);
    const int m = 3 + seed % 5;  // up to 7 clusters: 5040 orders
    const ClusterGraph g = test::randomGraph(m, 1, rng, 20.0);
    const Allocation a = TsgaAllocator().allocate(g, std::vector<int>{0});
    ASSERT_EQ(a.assignments.size(), 1u);
    expectDisjointAndComplete(a, m);
    EXPECT_NEAR(a.assignments[0].utility, bruteForceSingleUav(g, 0), 1e-12) << "seed " << seed;
  }
  // And on a larger set, the same value as solving maxATSP(U) directly.
  test::TestRng rng(5);
  const ClusterGraph g = test::randomGraph(40, 1, rng);
  tsp::CostMatrix f(41);
  std::vector<int> nodes{g.uavNode(0)};
  for (int v = 0; v < 40; ++v) nodes.push_back(v);
  for (int a = 0; a < 41; ++a)
    for (int b = 1; b < 41; ++b)
      if (a != b) f(a, b) = g.utility(nodes[a], nodes[b]);
  tsp::SolverConfig sc;
  sc.max_kicks = 2000;
  const double direct = tsp::solveMaxUtilityPath(f, 0, sc).utility;
  const double tsga = TsgaAllocator().allocate(g, std::vector<int>{0}).totalUtility();
  EXPECT_NEAR(tsga, direct, 0.01 * direct);
}

TEST(TsgaAllocator, DeterministicForAConfig) {
  test::TestRng rng(3);
  const ClusterGraph g = test::randomGraph(60, 3, rng);
  const std::vector<int> uavs{0, 1, 2};
  const Allocation a = TsgaAllocator().allocate(g, uavs);
  const Allocation b = TsgaAllocator().allocate(g, uavs);
  for (std::size_t k = 0; k < uavs.size(); ++k) {
    EXPECT_EQ(a.assignments[k].clusters, b.assignments[k].clusters);
    EXPECT_EQ(a.assignments[k].utility, b.assignments[k].utility);
  }
}

TEST(TsgaAllocator, TheSameAllocationOnAnyNumberOfThreads) {
  // Three threads, each index on its own: the final solves really run concurrently.
  const ParallelFor threads = [](std::size_t count, const std::function<void(std::size_t)>& body) {
    std::vector<std::thread> pool;
    for (std::size_t i = 0; i < count; ++i) pool.emplace_back(body, i);
    for (auto& t : pool) t.join();
  };
  for (int seed = 0; seed < 6; ++seed) {
    test::TestRng rng(static_cast<std::uint64_t>(seed) + 40);
    const int n = 2 + seed % 4;
    const ClusterGraph g = test::randomGraph(30 + 10 * seed, n, rng);
    std::vector<int> uavs(static_cast<std::size_t>(n));
    std::iota(uavs.begin(), uavs.end(), 0);
    TsgaConfig parallel;
    parallel.parallel_for = threads;
    const Allocation a = TsgaAllocator().allocate(g, uavs);
    const Allocation b = TsgaAllocator(parallel).allocate(g, uavs);
    ASSERT_EQ(a.assignments.size(), b.assignments.size());
    for (std::size_t k = 0; k < a.assignments.size(); ++k) {
      EXPECT_EQ(a.assignments[k].clusters, b.assignments[k].clusters) << "seed " << seed;
      EXPECT_EQ(a.assignments[k].utility, b.assignments[k].utility) << "seed " << seed;
    }
  }
}

TEST(TsgaAllocator, IdleUavGetsOnlyClustersNoOtherUavHolds) {
  test::TestRng rng(8);
  const ClusterGraph g = test::randomGraph(30, 3, rng);
  const Allocation first = TsgaAllocator().allocate(g, std::vector<int>{0, 1, 2});
  // UAV 2 finished its path; the others still hold theirs.
  std::vector<int> held;
  for (std::size_t k = 0; k < 2; ++k) {
    held.insert(held.end(), first.assignments[k].clusters.begin(),
                first.assignments[k].clusters.end());
  }
  std::sort(held.begin(), held.end());
  const Allocation idle = TsgaAllocator().allocate(g, std::vector<int>{2}, held);
  ASSERT_EQ(idle.assignments.size(), 1u);
  for (int v : idle.assignments[0].clusters)
    EXPECT_FALSE(std::binary_search(held.begin(), held.end(), v)) << v;
  EXPECT_EQ(idle.assignments[0].clusters.size(), 30u - held.size());
}

TEST(TsgaAllocator, EdgeCases) {
  test::TestRng rng(2);
  const ClusterGraph g = test::randomGraph(5, 2, rng);
  EXPECT_TRUE(TsgaAllocator().allocate(g, {}).assignments.empty());
  const Allocation none =
      TsgaAllocator().allocate(g, std::vector<int>{1}, std::vector<int>{0, 1, 2, 3, 4});
  ASSERT_EQ(none.assignments.size(), 1u);
  EXPECT_TRUE(none.assignments[0].clusters.empty());
  EXPECT_EQ(none.assignments[0].utility, 0.0);
  EXPECT_THROW(TsgaAllocator().allocate(g, std::vector<int>{2}), std::invalid_argument);
}

}  // namespace
}  // namespace gs::planner::allocation
