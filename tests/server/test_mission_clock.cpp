// MissionClock with a real FleetRegistry and a fleet that answers ticks in the link: lockstep
// time, completion, loss of a silent UAV, every way of aborting and its reason.
#include "gs/server/mission_clock.h"

#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <thread>

#include "registry_fixtures.h"

namespace gs::server {
namespace {

// Acknowledges every tick for the UAVs in `answering`, as uav-sim would after its step.
class AnsweringFleet : public FleetLink {
 public:
  AnsweringFleet(FleetRegistry* fleet, std::set<uint32_t> answering)
      : fleet_(fleet), answering_(std::move(answering)) {}
  protocol::Status sendPlan(const protocol::PathAssignment&) override { return std::nullopt; }
  protocol::Status sendMissionState(const protocol::MissionState&) override { return std::nullopt; }
  protocol::Status sendTick(const protocol::ClockTick& tick) override {
    ++ticks;
    last_hold_ns = tick.hold_ns;
    for (uint32_t id : answering_) {
      protocol::StepDone d;
      d.uav_id = id;
      d.step_id = tick.step_id;
      d.state.uav_id = id;
      d.state.status = protocol::UavStatus::kIdle;
      fleet_->stepDone(d);
    }
    return std::nullopt;
  }
  int ticks = 0;
  int64_t last_hold_ns = 0;

 private:
  FleetRegistry* fleet_;
  std::set<uint32_t> answering_;
};

MissionClockConfig lockstep(int uavs) {
  MissionClockConfig c;
  c.step_s = 0.2;
  c.expected_uavs = uavs;
  c.lost_timeout_s = 0.2;
  c.start_timeout_s = 5;
  c.sim_timeout_s = 100;
  return c;
}

TEST(MissionClock, LockstepTicksUntilThePlanSaysNothingIsLeft) {
  FleetRegistry fleet(nullptr);
  ASSERT_FALSE(fleet.hello(test::hello(0)));
  AnsweringFleet link(&fleet, {0});
  MissionClock clock(lockstep(1), &fleet, nullptr);
  clock.setFleetLink(&link);
  int settled = 0;
  MissionSteps steps;
  steps.settle = [&] { ++settled; };
  steps.plan = [](double t) {
    return t > 0.99 ? std::optional<MissionEnd>(MissionEnd{}) : std::nullopt;
  };
  EXPECT_EQ(clock.run(steps), protocol::MissionPhase::kComplete);
  EXPECT_EQ(clock.step(), 5u);
  EXPECT_EQ(settled, 5);
  EXPECT_EQ(link.ticks, 5);
  EXPECT_NEAR(clock.completionTime(), 1.0, 1e-9);
  EXPECT_EQ(clock.endReason(), "");  // the plan step gave no reason
}

TEST(MissionClock, TheWallTimeOfEachPartOfATickIsAddedUp) {
  FleetRegistry fleet(nullptr);
  ASSERT_FALSE(fleet.hello(test::hello(0)));
  AnsweringFleet link(&fleet, {0});
  MissionClock clock(lockstep(1), &fleet, nullptr);
  clock.setFleetLink(&link);
  MissionSteps steps;
  steps.settle = [] { std::this_thread::sleep_for(std::chrono::milliseconds(2)); };
  steps.plan = [](double t) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return t > 0.99 ? std::optional<MissionEnd>(MissionEnd{}) : std::nullopt;
  };
  steps.after = [](uint64_t) { std::this_thread::sleep_for(std::chrono::milliseconds(4)); };
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(clock.run(steps), protocol::MissionPhase::kComplete);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const ClockWallTime w = clock.wallTime();
  EXPECT_EQ(w.ticks, 5u);
  EXPECT_GE(w.settle, 5 * 0.002);
  EXPECT_GE(w.plan, 5 * 0.010);
  EXPECT_GE(w.after, 5 * 0.004);
  EXPECT_LE(w.send + w.wait_fleet + w.settle + w.record + w.plan + w.after, wall);
}

TEST(MissionClock, ASilentUavIsLostAndTheRestCarryOn) {
  FleetRegistry fleet(nullptr);
  ASSERT_FALSE(fleet.hello(test::hello(0)));
  ASSERT_FALSE(fleet.hello(test::hello(1)));
  AnsweringFleet link(&fleet, {0});  // UAV 1 never answers
  MissionClock clock(lockstep(2), &fleet, nullptr);
  clock.setFleetLink(&link);
  MissionSteps steps;
  steps.plan = [](double t) {
    return t > 0.5 ? std::optional<MissionEnd>(MissionEnd{}) : std::nullopt;
  };
  EXPECT_EQ(clock.run(steps), protocol::MissionPhase::kComplete);
  fleet.read([](const UavRegistry& r) {
    EXPECT_FALSE(r.find(0)->lost);
    EXPECT_TRUE(r.find(1)->lost);
  });
}

TEST(MissionClock, EveryWayOfAbortingSaysWhy) {
  {  // nobody comes
    FleetRegistry fleet(nullptr);
    auto c = lockstep(1);
    c.start_timeout_s = 0.1;
    MissionClock clock(c, &fleet, nullptr);
    EXPECT_EQ(clock.run({}), protocol::MissionPhase::kAborted);
    EXPECT_EQ(clock.endReason(), "timed out waiting for 1 UAVs (0 came)");
  }
  {  // the whole fleet falls silent, and nobody rejoins
    FleetRegistry fleet(nullptr);
    ASSERT_FALSE(fleet.hello(test::hello(0)));
    AnsweringFleet link(&fleet, {});
    auto c = lockstep(1);
    c.rejoin_timeout_s = 0.3;
    MissionClock clock(c, &fleet, nullptr);
    clock.setFleetLink(&link);
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(clock.run({}), protocol::MissionPhase::kAborted);
    EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(300));
    EXPECT_EQ(clock.endReason(), "fleet lost: no live UAV for 0 s");
  }
  {  // sim-time limit
    FleetRegistry fleet(nullptr);
    ASSERT_FALSE(fleet.hello(test::hello(0)));
    AnsweringFleet link(&fleet, {0});
    auto c = lockstep(1);
    c.sim_timeout_s = 1.0;
    MissionClock clock(c, &fleet, nullptr);
    clock.setFleetLink(&link);
    MissionSteps steps;
    steps.plan = [](double) { return std::optional<MissionEnd>(); };
    EXPECT_EQ(clock.run(steps), protocol::MissionPhase::kAborted);
    EXPECT_EQ(clock.endReason(), "sim-time limit reached");
    EXPECT_GT(clock.simTime(), 1.0);
  }
  {  // stopped from another thread while waiting for the fleet
    FleetRegistry fleet(nullptr);
    MissionClock clock(lockstep(3), &fleet, nullptr);
    std::thread stopper([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      clock.requestStop("operator said so");
    });
    EXPECT_EQ(clock.run({}), protocol::MissionPhase::kAborted);
    stopper.join();
    EXPECT_EQ(clock.endReason(), "operator said so");
  }
}

TEST(MissionClock, AFleetThatRejoinsInTimeCarriesOn) {
  FleetRegistry fleet(nullptr);
  ASSERT_FALSE(fleet.hello(test::hello(0)));
  AnsweringFleet link(&fleet, {0});
  auto c = lockstep(1);
  c.rejoin_timeout_s = 10;
  MissionClock clock(c, &fleet, nullptr);
  clock.setFleetLink(&link);
  std::thread rejoin;
  MissionSteps steps;
  steps.plan = [&](double t) -> std::optional<MissionEnd> {
    if (clock.step() == 2) {
      fleet.markLost(0, "test");
      rejoin = std::thread([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        fleet.hello(test::hello(0));  // a restarted process
      });
    }
    if (t > 1.5) return MissionEnd{protocol::MissionPhase::kComplete, "done"};
    return std::nullopt;
  };
  EXPECT_EQ(clock.run(steps), protocol::MissionPhase::kComplete);
  rejoin.join();
  EXPECT_EQ(clock.endReason(), "done");
}

TEST(MissionClock, AUavThatRegisteredLongBeforeTheStartIsNotSilent) {
  FleetRegistry fleet(nullptr);
  ASSERT_FALSE(fleet.hello(test::hello(0)));  // registered, then the fleet waits for UAV 1
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // > lost_timeout_s (0.2 s)
  ASSERT_FALSE(fleet.hello(test::hello(1)));
  AnsweringFleet link(&fleet, {0, 1});
  MissionClock clock(lockstep(2), &fleet, nullptr);
  clock.setFleetLink(&link);
  MissionSteps steps;
  steps.plan = [](double t) {
    return t > 0.3 ? std::optional<MissionEnd>(MissionEnd{}) : std::nullopt;
  };
  EXPECT_EQ(clock.run(steps), protocol::MissionPhase::kComplete);
  EXPECT_FALSE(fleet.read([](const UavRegistry& r) { return r.find(0)->lost; }));
}

TEST(MissionClock, StartOverRestNeedsAUavAndStartsWithFewerThanExpected) {
  FleetRegistry fleet(nullptr);
  MissionClock clock(lockstep(3), &fleet, nullptr);
  const auto none = clock.requestStart();
  ASSERT_TRUE(none);
  EXPECT_EQ(none->http_status, 409);
  EXPECT_EQ(none->field, "uavs");
  ASSERT_FALSE(fleet.hello(test::hello(0)));
  AnsweringFleet link(&fleet, {0});
  clock.setFleetLink(&link);
  ASSERT_FALSE(clock.requestStart());
  MissionSteps steps;
  steps.plan = [](double) { return std::optional<MissionEnd>(MissionEnd{}); };
  EXPECT_EQ(clock.run(steps), protocol::MissionPhase::kComplete);
  const auto again = clock.requestStart();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->field, "state");
}

TEST(MissionClock, ChargedPlanningTimeAdvancesSimTimeAndIsAnnouncedInTheTick) {
  FleetRegistry fleet(nullptr);
  ASSERT_FALSE(fleet.hello(test::hello(0)));
  AnsweringFleet link(&fleet, {0});
  auto c = lockstep(1);
  c.charge_planning_time = true;
  MissionClock clock(c, &fleet, nullptr);
  clock.setFleetLink(&link);
  double charged_s = 0;
  MissionSteps steps;
  steps.plan = [&](double) {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    return clock.step() == 3 ? std::optional<MissionEnd>(MissionEnd{}) : std::nullopt;
  };
  steps.charged = [&](double, double hold_s) { charged_s += hold_s; };
  EXPECT_EQ(clock.run(steps), protocol::MissionPhase::kComplete);
  EXPECT_GE(charged_s, 3 * 0.03);
  EXPECT_GT(link.last_hold_ns, 0);
  // Three steps of 0.2 s plus the two holds the clock charged before ticks 2 and 3.
  EXPECT_GE(clock.simTime(), 0.6 + 2 * 0.03 - 1e-9);
}

// A resumed free-running mission goes on from the restored clock: sim time never goes back.
TEST(MissionClock, AResumedFreeRunningClockGoesOnFromWhereItLeftOff) {
  FleetRegistry fleet(nullptr);
  ASSERT_FALSE(fleet.hello(test::hello(0)));
  AnsweringFleet link(&fleet, {0});
  MissionClockConfig c = lockstep(1);
  c.mode = ClockMode::kFreeRunning;
  c.time_scale = 10.0;
  c.sim_timeout_s = 1000;
  MissionClock clock(c, &fleet, nullptr);
  clock.setFleetLink(&link);
  clock.restore(500, 100.0);
  double first = -1.0, last = -1.0;
  MissionSteps steps;
  steps.plan = [&](double t) {
    if (first < 0) first = t;
    last = t;
    return t > 101.0 ? std::optional<MissionEnd>(MissionEnd{}) : std::nullopt;
  };
  EXPECT_EQ(clock.run(steps), protocol::MissionPhase::kComplete);
  EXPECT_GE(first, 100.0);
  EXPECT_GT(last, 101.0);
  EXPECT_GT(clock.step(), 500u);
}

}  // namespace
}  // namespace gs::server
