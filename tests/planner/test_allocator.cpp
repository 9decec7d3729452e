#include "gs/planner/allocation/allocator.h"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace gs::planner::allocation
