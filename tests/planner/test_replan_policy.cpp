#include "gs/planner/allocation/replan_policy.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gs::planner::allocation {
namespace {

TEST(ReplanPolicy, FiresAtExactlyTheConfiguredFraction) {
  const ReplanPolicy half({0.5});
  EXPECT_EQ(half.decide({10, 4, false, true}), ReplanAction::kKeep);
  EXPECT_EQ(half.decide({10, 5, false, true}), ReplanAction::kReplan);
  EXPECT_EQ(half.decide({10, 6, false, true}), ReplanAction::kReplan);
  EXPECT_EQ(half.decide({7, 3, false, true}), ReplanAction::kKeep);
  EXPECT_EQ(half.decide({7, 4, false, true}), ReplanAction::kReplan);
  const ReplanPolicy tenth({0.1});
  // 0.1 * 30 is 3.0000000000000004 in binary: exactly 3 of 30 must still fire.
  EXPECT_EQ(tenth.decide({30, 2, false, true}), ReplanAction::kKeep);
  EXPECT_EQ(tenth.decide({30, 3, false, true}), ReplanAction::kReplan);
  const ReplanPolicy all({1.0});
  EXPECT_EQ(all.decide({9, 8, false, true}), ReplanAction::kKeep);
  EXPECT_EQ(all.decide({9, 9, false, true}), ReplanAction::kReplan);
}

TEST(ReplanPolicy, IdleAndEmptyPlans) {
  const ReplanPolicy p;
  EXPECT_EQ(p.decide({10, 0, true, true}), ReplanAction::kAssignIdle);
  EXPECT_EQ(p.decide({0, 0, false, false}), ReplanAction::kAssignIdle);
  EXPECT_EQ(p.decide({0, 0, false, true}), ReplanAction::kReplan);
}

TEST(ReplanPolicy, RejectsBadInput) {
  EXPECT_THROW(ReplanPolicy({0.0}), std::invalid_argument);
  EXPECT_THROW(ReplanPolicy({1.5}), std::invalid_argument);
  EXPECT_THROW(ReplanPolicy({std::nan("")}), std::invalid_argument);
  const ReplanPolicy p;
  EXPECT_THROW(p.decide({3, 4, false, true}), std::invalid_argument);
  EXPECT_THROW(p.decide({-1, 0, false, true}), std::invalid_argument);
}

}  // namespace
}  // namespace gs::planner::allocation
