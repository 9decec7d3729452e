// coveringMembers: the subset of a cluster's poses a UAV flies to; MissionPlanner's config checks.
#include <gtest/gtest.h>

#include <cmath>

#include "gs/planner/mission_planner.h"

namespace gs::planner {
namespace {

Cluster clusterOf(std::vector<std::uint32_t> members,
                  const std::vector<std::vector<std::uint32_t>>& visible) {
  Cluster c;
  c.viewpoints = std::move(members);
  for (std::uint32_t vp : c.viewpoints)
    c.covered.insert(c.covered.end(), visible[vp].begin(), visible[vp].end());
  std::sort(c.covered.begin(), c.covered.end());
  c.covered.erase(std::unique(c.covered.begin(), c.covered.end()), c.covered.end());
  return c;
}

TEST(CoveringMembers, SkipsPosesWhoseIsesOthersAlreadySee) {
  // Pose 1 sees everything 0 and 2 see; 3 adds ISE 9 only.
  const std::vector<std::vector<std::uint32_t>> visible = {{1, 2}, {1, 2, 3, 4, 5}, {4, 5}, {5, 9}};
  const Cluster c = clusterOf({0, 1, 2, 3}, visible);
  EXPECT_EQ(coveringMembers(c, visible, 0), (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(coveringMembers(c, visible, 1), (std::vector<int>{1, 3}));
  EXPECT_EQ(coveringMembers(c, visible, 2), (std::vector<int>{2, 1, 3}));
}

TEST(CoveringMembers, CoversTheClusterGainFromAnyEntry) {
  std::vector<std::vector<std::uint32_t>> visible;
  for (std::uint32_t q = 0; q < 12; ++q) visible.push_back({q, q + 1, q + 2, 40 + q % 3});
  std::vector<std::uint32_t> members;
  for (std::uint32_t q = 0; q < 12; ++q) members.push_back(q);
  const Cluster c = clusterOf(members, visible);
  for (int entry = 0; entry < 12; ++entry) {
    const std::vector<int> picked = coveringMembers(c, visible, entry);
    ASSERT_FALSE(picked.empty());
    EXPECT_EQ(picked.front(), entry);
    EXPECT_LT(picked.size(), members.size());
    std::vector<std::uint32_t> seen;
    for (int m : picked) seen.insert(seen.end(), visible[m].begin(), visible[m].end());
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
    EXPECT_EQ(seen, c.covered) << "entry " << entry;
  }
}

TEST(CoveringMembers, StopsWhenTheNextMemberAddsTooFewIses) {
  // From 0: pose 1 adds three ISEs, pose 3 one more (ISE 9), pose 2 nothing new after 1.
  const std::vector<std::vector<std::uint32_t>> visible = {{1, 2}, {1, 2, 3, 4, 5}, {4, 5}, {5, 9}};
  const Cluster c = clusterOf({0, 1, 2, 3}, visible);
  EXPECT_EQ(coveringMembers(c, visible, 0, 1), (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(coveringMembers(c, visible, 0, 2), (std::vector<int>{0, 1}));
  EXPECT_EQ(coveringMembers(c, visible, 0, 3), (std::vector<int>{0, 1}));
  EXPECT_EQ(coveringMembers(c, visible, 0, 4), (std::vector<int>{0}));
  // The entry is always flown, and a threshold below 1 means 1.
  EXPECT_EQ(coveringMembers(c, visible, 3, 100), (std::vector<int>{3}));
  EXPECT_EQ(coveringMembers(c, visible, 0, 0), coveringMembers(c, visible, 0, 1));
}

TEST(CoveringMembers, SingleMemberAndEmptySets) {
  const std::vector<std::vector<std::uint32_t>> visible = {{}, {}};
  const Cluster c = clusterOf({0, 1}, visible);
  EXPECT_EQ(coveringMembers(c, visible, 1), (std::vector<int>{1}));
}

TEST(MissionPlannerConfig, BadAlgorithmFirstClusterShiftOrMemberThresholdThrows) {
  MissionPlannerConfig c;
  EXPECT_EQ(c.first_cluster, "tour");  // the library default is the paper's order
  EXPECT_NO_THROW(MissionPlanner{c});
  c.first_cluster = "best";
  EXPECT_NO_THROW(MissionPlanner{c});
  c.first_cluster = "nearest";
  EXPECT_THROW(MissionPlanner{c}, std::invalid_argument);
  c.first_cluster = "tour";
  c.algorithm = "greedy";
  EXPECT_THROW(MissionPlanner{c}, std::invalid_argument);
  c.algorithm = "tsga";
  EXPECT_EQ(c.frontier_shift, 0.0);  // centred viewpoints, as in the paper
  for (double shift : {-0.5, 1.0, std::nan("")}) {
    c.frontier_shift = shift;
    EXPECT_THROW(MissionPlanner{c}, std::invalid_argument) << shift;
  }
  c.frontier_shift = 0.5;
  EXPECT_NO_THROW(MissionPlanner{c});
  c.min_member_ises = 0;
  EXPECT_THROW(MissionPlanner{c}, std::invalid_argument);
}

}  // namespace
}  // namespace gs::planner
