// The station's separation step on a real registry: plans already sent are what a new plan
// waits for, in lockstep (as sent) and free-running (re-anchored at the reported state).
#include "gs/server/fleet_separation.h"

#include <gtest/gtest.h>

#include "registry_fixtures.h"

#include <numbers>

namespace gs::server {
namespace {

using planner::PlannedWaypoint;
using planner::Trajectory;

using test::hello;

void report(UavRegistry* reg, uint32_t id, const Eigen::Vector3d& p, double yaw,
            uint64_t plan_id = 0, uint32_t next_waypoint = 0) {
  protocol::UavState s;
  s.uav_id = id;
  s.T_W_B.translation = p;
  s.T_W_B.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  s.plan_id = plan_id;
  s.waypoint_index = next_waypoint;
  ASSERT_FALSE(reg->updateState(s));
}

protocol::Scenario scenario() {
  protocol::Scenario s;  // speed 0.5 m/s, 45 deg/s, 1 s sensing, radius 1 m, margin 0.5 m
  return s;
}

class FleetSeparationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(registry_.registerUav(hello(0)));
    ASSERT_FALSE(registry_.registerUav(hello(1)));
    report(&registry_, 0, {-6, 0, 2}, 0.0);
    report(&registry_, 1, {0, -8, 2}, std::numbers::pi / 2);
  }
  // UAV 0 was sent a plan crossing the origin at t = 12 s.
  std::vector<PlannedWaypoint> first_ = {{{6, 0, 2}, 0.0, true, 0.0}};
  std::vector<PlannedWaypoint> crossing_ = {{{0, 6, 2}, std::numbers::pi / 2, true, 0.0}};
  UavRegistry registry_;
  planner::MotionModel model_;
};

TEST_F(FleetSeparationTest, LockstepWaitsForThePlanSentFirst) {
  FleetSeparation sep(scenario(), {});
  std::vector<PlannedWaypoint> first = first_;
  ASSERT_TRUE(sep.deconflict(0, registry_, 0.0, &first));
  sep.planSent(0, *registry_.find(0), 0.0, first);
  std::vector<PlannedWaypoint> second = crossing_;
  bool shortened = true;
  ASSERT_TRUE(sep.deconflict(1, registry_, 0.0, &second, &shortened));
  EXPECT_FALSE(shortened);
  ASSERT_EQ(second.size(), 2u);  // a hold at the start, then the crossing
  EXPECT_GT(second[0].hold_s, 0.0);
  const Trajectory a = Trajectory::fromPlan({-6, 0, 2}, 0.0, 0.0, first, model_);
  const Trajectory b = Trajectory::fromPlan({0, -8, 2}, std::numbers::pi / 2, 0.0, second, model_);
  EXPECT_GE(planner::closestApproach(a, b, 0.0, 2.5).distance, 2.5 - 1e-9);
  const auto stats = sep.statsJson();
  EXPECT_EQ(stats["plans_with_waits"], 1);
  EXPECT_EQ(stats["plans_refused"], 0);
}

// Free-running, UAV 0 reported itself half-way with its plan: the new plan is checked against
// the rest of that plan from where UAV 0 is now.
TEST_F(FleetSeparationTest, FreeRunningReanchorsAtTheReportedState) {
  FleetSeparationConfig config;
  config.free_running = true;
  FleetSeparation sep(scenario(), config);
  registry_.find(0)->plan_id = 7;
  registry_.find(0)->plan = {{{6, 0, 2}, 0.0, true, 0.0}};
  report(&registry_, 0, {-3, 0, 2}, 0.0, 7, 0);  // 6 s late against a t = 0 start
  std::vector<PlannedWaypoint> second = crossing_;
  ASSERT_TRUE(sep.deconflict(1, registry_, 0.0, &second));
  const Trajectory a =
      Trajectory::fromPlan({-3, 0, 2}, 0.0, 0.0, {{{{6, 0, 2}, 0.0, true, 0}}}, model_);
  const Trajectory b = Trajectory::fromPlan({0, -8, 2}, std::numbers::pi / 2, 0.0, second, model_);
  EXPECT_GE(planner::closestApproach(a, b, 0.0, 2.5).distance, 2.5 - 1e-9);
}

// A UAV whose spot lies on a plan already sent cannot be given a plan that stays there; the
// station refuses rather than send an unsafe one, and the plan is left as it came.
TEST_F(FleetSeparationTest, RefusesWhatCannotBeMadeSafe) {
  FleetSeparation sep(scenario(), {});
  std::vector<PlannedWaypoint> through = {{{0, -8, 2}, 0.0, false, 0.0},
                                          {{6, -8, 2}, 0.0, true, 0.0}};
  report(&registry_, 0, {-6, -8, 2}, 0.0);
  sep.planSent(0, *registry_.find(0), 0.0, through);  // as if sent before UAV 1 arrived
  std::vector<PlannedWaypoint> stay = {{{0.5, -8, 2}, 0.0, true, 0.0}};
  const std::vector<PlannedWaypoint> before = stay;
  EXPECT_FALSE(sep.deconflict(1, registry_, 0.0, &stay));
  EXPECT_EQ(stay.size(), before.size());
  EXPECT_EQ(sep.statsJson()["plans_refused"], 1);
}

// A lost UAV flies no plan: it is where it was last seen, not where its last plan would have
// taken it. UAV 0 was sent a plan to (6, 0, 2) and lost at (-6, 0, 2): a plan for UAV 1 ending
// at (6, 0, 2) needs no wait, one passing (-6, 0, 2) is shortened before it.
TEST_F(FleetSeparationTest, ALostUavIsWhereItWasLastSeen) {
  FleetSeparation sep(scenario(), {});
  sep.planSent(0, *registry_.find(0), 0.0, first_);
  registry_.markLost(0);
  std::vector<PlannedWaypoint> to_its_plan_end = {{{6, -3, 2}, 0.0, true, 0.0},
                                                  {{6, 0, 2}, 0.0, true, 0.0}};
  bool shortened = true;
  ASSERT_TRUE(sep.deconflict(1, registry_, 0.0, &to_its_plan_end, &shortened));
  EXPECT_FALSE(shortened);
  EXPECT_EQ(to_its_plan_end.size(), 2u);
  EXPECT_EQ(to_its_plan_end[0].hold_s, 0.0);
  std::vector<PlannedWaypoint> by_its_spot = {{{-3, -6, 2}, 0.0, true, 0.0},
                                              {{-6, -0.5, 2}, 0.0, true, 0.0}};
  ASSERT_TRUE(sep.deconflict(1, registry_, 0.0, &by_its_spot, &shortened));
  EXPECT_TRUE(shortened);
  EXPECT_EQ(by_its_spot.size(), 1u);
}

// What the planner routes the asking UAVs around: the hover ending each plan still flown, and a
// lost UAV where it was last seen; never the asking UAVs themselves.
TEST_F(FleetSeparationTest, KeepOutsAreWherePlansEndAndWhereLostUavsWere) {
  FleetSeparation sep(scenario(), {});
  sep.planSent(0, *registry_.find(0), 0.0, first_);
  const uint32_t asking_1[] = {1};
  auto k = sep.keepOuts(registry_, 3.0, asking_1);
  ASSERT_EQ(k.size(), 1u);
  EXPECT_EQ(k[0].uav_id, 0u);
  EXPECT_TRUE(k[0].center_W.isApprox(Eigen::Vector3d(6, 0, 2)));  // its plan's end
  EXPECT_DOUBLE_EQ(k[0].radius, scenario().uav.minSeparation());
  EXPECT_FALSE(k[0].lasting);
  const uint32_t asking_both[] = {0, 1};
  EXPECT_TRUE(sep.keepOuts(registry_, 3.0, asking_both).empty());
  registry_.markLost(0);  // lost: where it was last seen, whether it asks or not
  k = sep.keepOuts(registry_, 3.0, asking_both);
  ASSERT_EQ(k.size(), 1u);
  EXPECT_TRUE(k[0].center_W.isApprox(Eigen::Vector3d(-6, 0, 2)));
  EXPECT_TRUE(k[0].lasting);
  FleetSeparationConfig off;
  off.enabled = false;
  EXPECT_TRUE(FleetSeparation(scenario(), off).keepOuts(registry_, 3.0, asking_1).empty());
}

TEST_F(FleetSeparationTest, DisabledLeavesPlansAlone) {
  FleetSeparationConfig config;
  config.enabled = false;
  FleetSeparation sep(scenario(), config);
  sep.planSent(0, *registry_.find(0), 0.0, first_);
  std::vector<PlannedWaypoint> second = crossing_;
  EXPECT_TRUE(sep.deconflict(1, registry_, 0.0, &second));
  EXPECT_EQ(second.size(), 1u);
}

}  // namespace
}  // namespace gs::server
