#include "gs/planner/allocation/nnb_allocator.h"

#include <gtest/gtest.h>

#include <limits>

#include "allocation_test_graphs.h"

namespace gs::planner::allocation {
namespace {

TEST(NnbAllocator, SingleUavTakesTheArgmax) {
  test::TestRng rng(1);
  const ClusterGraph g = test::randomGraph(30, 1, rng);
  const Allocation a = NnbAllocator().allocate(g, std::vector<int>{0});
  ASSERT_EQ(a.assignments.size(), 1u);
  ASSERT_EQ(a.assignments[0].clusters.size(), 1u);
  int argmax = 0;
  for (int v = 1; v < g.num_clusters; ++v)
    if (g.utility(g.uavNode(0), v) > g.utility(g.uavNode(0), argmax)) argmax = v;
  EXPECT_EQ(a.assignments[0].clusters[0], argmax);
  EXPECT_DOUBLE_EQ(a.assignments[0].utility, g.utility(g.uavNode(0), argmax));
}

TEST(NnbAllocator, NeverTwoUavsOnOneClusterAndConflictsGoToTheHigherUtility) {
  // Both UAVs prefer cluster 0; UAV 1 is closer, so it wins and UAV 0 takes its second best.
  const ClusterGraph g =
      test::planarGraph({{0, 0}, {10, 0}, {-30, 0}}, {{-3, 0}, {1, 0}}, {0.5, 0.2, 0.3}, {0, 0, 0});
  const Allocation a = NnbAllocator().allocate(g, std::vector<int>{0, 1});
  ASSERT_EQ(a.assignments.size(), 2u);
  EXPECT_EQ(a.assignments[1].clusters, std::vector<int>{0});
  const double f1 = g.utility(g.uavNode(0), 1), f2 = g.utility(g.uavNode(0), 2);
  EXPECT_EQ(a.assignments[0].clusters, std::vector<int>{f1 > f2 ? 1 : 2});
}

TEST(NnbAllocator, DisjointOnRandomGraphsAndRespectsExclusions) {
  for (int seed = 0; seed < 20; ++seed) {
    test::TestRng rng(static_cast<std::uint64_t>(seed) + 40);
    const ClusterGraph g = test::randomGraph(8, 5, rng);
    const std::vector<int> excluded{0, 3, 5};
    const Allocation a = NnbAllocator().allocate(g, std::vector<int>{0, 1, 2, 3, 4}, excluded);
    std::vector<int> count(8, 0);
    for (const auto& as : a.assignments) {
      EXPECT_LE(as.clusters.size(), 1u);
      for (int v : as.clusters) ++count[static_cast<std::size_t>(v)];
    }
    for (int v = 0; v < 8; ++v) EXPECT_LE(count[static_cast<std::size_t>(v)], 1);
    for (int v : excluded) EXPECT_EQ(count[static_cast<std::size_t>(v)], 0);
    // Five clusters available and five UAVs: every UAV gets one.
    for (const auto& as : a.assignments) EXPECT_EQ(as.clusters.size(), 1u);
  }
}

TEST(NnbAllocator, MoreUavsThanClustersAndUnreachableClusters) {
  auto g = test::planarGraph({{0, 0}, {5, 0}}, {{0, 1}, {0, 2}, {0, 3}}, {0.5, 0.5}, {0, 0});
  for (int from = 0; from < g.numNodes(); ++from)
    g.inter(from, 1) = std::numeric_limits<double>::infinity();
  const Allocation a = NnbAllocator().allocate(g, std::vector<int>{0, 1, 2});
  int assigned = 0;
  for (const auto& as : a.assignments) assigned += static_cast<int>(as.clusters.size());
  EXPECT_EQ(assigned, 1);  // cluster 1 is unreachable and never handed out
  EXPECT_EQ(a.assignments[0].clusters, std::vector<int>{0});
}

}  // namespace
}  // namespace gs::planner::allocation
