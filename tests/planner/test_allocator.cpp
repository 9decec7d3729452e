#include "gs/planner/allocation/allocator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "allocation_test_graphs.h"
#include "gs/planner/allocation/tsga_allocator.h"

namespace gs::planner::allocation {
namespace {

TEST(Allocator, RequestChecks) {
  const auto g = ClusterGraph::sized(3, 2);
  EXPECT_EQ(checkAllocationRequest(g, std::vector<int>{0, 1}, std::vector<int>{2}),
            (std::vector<char>{1, 1, 0}));
  EXPECT_THROW(checkAllocationRequest(g, std::vector<int>{2}, {}), std::invalid_argument);
  EXPECT_THROW(checkAllocationRequest(g, std::vector<int>{1, 1}, {}), std::invalid_argument);
  EXPECT_THROW(checkAllocationRequest(g, std::vector<int>{0}, std::vector<int>{3}),
               std::invalid_argument);
  auto broken = g;
  broken.gain.clear();
  EXPECT_THROW(checkAllocationRequest(broken, std::vector<int>{0}, {}), std::invalid_argument);
}

TEST(Allocator, OwnersAndTotals) {
  Allocation a;
  a.assignments = {{0, {2, 0}, 0.5}, {1, {1}, 0.25}};
  EXPECT_EQ(a.owners(4), (std::vector<int>{0, 1, 0, -1}));
  EXPECT_DOUBLE_EQ(a.totalUtility(), 0.75);
}

TEST(Allocator, SequenceUtilitySumsConsecutivePairsFromTheStart) {
  auto g = ClusterGraph::sized(2, 1);
  g.gain = {0.5, 0.5};
  g.lambda_tc = 1.0;
  g.lambda_ic = 0.0;
  g.inter(g.uavNode(0), 0) = 1.0;
  g.inter(0, 1) = 2.0;
  EXPECT_DOUBLE_EQ(sequenceUtility(g, 0, std::vector<int>{0, 1}),
                   0.5 * std::exp(-1.0) + 0.5 * std::exp(-2.0));
}

// Group A of 6 clusters around x = -40, group B around x = +40, 2 m apart within a group.
struct TwoGroups {
  std::vector<test::Point> clusters;
  ClusterGraph graph;
};

TwoGroups twoGroups(const std::vector<test::Point>& uavs) {
  TwoGroups t;
  std::vector<double> gains, intra;
  for (int i = 0; i < 6; ++i)
    for (double x0 : {-40.0, 40.0}) {
      t.clusters.emplace_back(x0 + (i % 3) * 2.0, (i / 3) * 2.0);
      gains.push_back(0.05 + 0.01 * i);
      intra.push_back(1.0);
    }
  t.graph = test::planarGraph(t.clusters, uavs, gains, intra);
  t.graph.lambda_tc = 0.1;
  return t;
}

TEST(AllocateFor, UavsKeepingTheirPlansTakeTheClustersNearerThem) {
  // UAV 0 (keeping its plan) at x = -5, UAV 1 (asking) at x = +5.
  const TwoGroups t = twoGroups({{-5, 0}, {5, 0}});
  const TsgaAllocator tsga;
  const std::vector<int> asking{1};
  const Allocation alone = allocateFor(tsga, t.graph, asking, false);
  ASSERT_EQ(alone.assignments.size(), 1u);
  EXPECT_EQ(alone.assignments[0].uav, 1);
  EXPECT_EQ(alone.assignments[0].clusters.size(), 12u);  // every cluster, both groups

  const Allocation fleet = allocateFor(tsga, t.graph, asking, true);
  ASSERT_EQ(fleet.assignments.size(), 1u);
  EXPECT_EQ(fleet.assignments[0].uav, 1);
  EXPECT_EQ(fleet.assignments[0].clusters.size(), 6u);
  for (int v : fleet.assignments[0].clusters) EXPECT_GT(t.clusters[v].first, 0.0) << v;
  EXPECT_NEAR(fleet.assignments[0].utility,
              sequenceUtility(t.graph, 1, fleet.assignments[0].clusters), 1e-12);
}

TEST(AllocateFor, AnAskingUavLeftWithNothingGetsTheAskingOnlyAllocation) {
  // UAV 0 (keeping its plan) between the groups, UAV 1 (asking) 200 m away: even the hop
  // from one group to the other beats UAV 1's approach, so UAV 0 would take every cluster.
  const TwoGroups t = twoGroups({{0, 1}, {0, 200}});
  const TsgaAllocator tsga;
  const std::vector<int> asking{1};
  const Allocation all = tsga.allocate(t.graph, std::vector<int>{0, 1});
  ASSERT_TRUE(all.assignments[1].clusters.empty()) << "test setup: UAV 0 should take all";
  const Allocation fleet = allocateFor(tsga, t.graph, asking, true);
  const Allocation alone = tsga.allocate(t.graph, asking);
  ASSERT_EQ(fleet.assignments.size(), 1u);
  EXPECT_EQ(fleet.assignments[0].clusters, alone.assignments[0].clusters);
  EXPECT_EQ(fleet.assignments[0].clusters.size(), 12u);
}

TEST(AllocateFor, EveryUavAskingIsThePlainAllocationAndBadIndicesThrow) {
  const TwoGroups t = twoGroups({{-5, 0}, {5, 0}});
  const TsgaAllocator tsga;
  const std::vector<int> both{0, 1};
  const Allocation a = allocateFor(tsga, t.graph, both, true);
  const Allocation b = tsga.allocate(t.graph, both);
  ASSERT_EQ(a.assignments.size(), 2u);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(a.assignments[i].clusters, b.assignments[i].clusters);
  EXPECT_THROW(allocateFor(tsga, t.graph, std::vector<int>{2}, true), std::invalid_argument);
  EXPECT_THROW(allocateFor(tsga, t.graph, std::vector<int>{1, 1}, true), std::invalid_argument);
}

TEST(LeadWithBestUtility, ASteppingStoneInFrontOfTheBestClusterMovesBehindIt) {
  // UAV at the origin; a low-gain cluster halfway to a valuable one, a third cluster beyond.
  auto g = test::planarGraph({{2.5, 0.0}, {5.0, 0.0}, {9.0, 0.0}}, {{0.0, 0.0}}, {0.01, 0.2, 0.1},
                             {1.0, 1.0, 1.0});
  g.lambda_tc = 0.3;
  const TsgaAllocator tsga;
  Allocation a = tsga.allocate(g, std::vector<int>{0});
  ASSERT_EQ(a.assignments[0].clusters, (std::vector<int>{0, 1, 2}))
      << "test setup: the maxATSP tour should enter the valuable cluster through the small one";
  leadWithBestUtility(g, a);
  EXPECT_EQ(a.assignments[0].clusters, (std::vector<int>{1, 0, 2}));
  EXPECT_DOUBLE_EQ(a.assignments[0].utility, sequenceUtility(g, 0, a.assignments[0].clusters));
}

TEST(LeadWithBestUtility, LeavesToursThatStartBestAndShortOnesAlone) {
  const auto g = test::planarGraph({{2.0, 0.0}, {4.0, 0.0}, {6.0, 0.0}}, {{0.0, 0.0}, {8.0, 0.0}},
                                   {0.2, 0.1, 0.1}, {1.0, 1.0, 1.0});
  Allocation a;
  a.assignments = {{0, {0, 2, 1}, 0.7}, {1, {1}, 0.3}, {1, {}, 0.0}};
  leadWithBestUtility(g, a);
  EXPECT_EQ(a.assignments[0].clusters, (std::vector<int>{0, 2, 1}));
  EXPECT_EQ(a.assignments[1].clusters, (std::vector<int>{1}));
  EXPECT_DOUBLE_EQ(a.assignments[1].utility, 0.3);  // a single cluster is not re-scored
  EXPECT_TRUE(a.assignments[2].clusters.empty());
  // Only the UAV's own start counts: from x = 8 cluster 2 is the best of {0, 2}.
  a.assignments = {{1, {0, 2}, 0.0}};
  leadWithBestUtility(g, a);
  EXPECT_EQ(a.assignments[0].clusters, (std::vector<int>{2, 0}));
}

TEST(LeadWithBestUtility, RejectsIndicesOutsideTheGraph) {
  const auto g = test::planarGraph({{2.0, 0.0}, {4.0, 0.0}}, {{0.0, 0.0}}, {0.2, 0.1}, {1.0, 1.0});
  Allocation bad_uav;
  bad_uav.assignments = {{1, {0, 1}, 0.0}};
  EXPECT_THROW(leadWithBestUtility(g, bad_uav), std::invalid_argument);
  Allocation bad_cluster;
  bad_cluster.assignments = {{0, {0, 2}, 0.0}};
  EXPECT_THROW(leadWithBestUtility(g, bad_cluster), std::invalid_argument);
  EXPECT_EQ(bad_cluster.assignments[0].clusters, (std::vector<int>{0, 2}));
}

}  // namespace
}  // namespace gs::planner::allocation
