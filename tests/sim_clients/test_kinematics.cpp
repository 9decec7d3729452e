// Kinematics on a polyline whose timing is worked out by hand:
//   start (0,0,0) yaw 0; speed 0.5 m/s, yaw rate 45 deg/s, sensing 1 s.
//   leg 1 -> (3,4,0) yaw 0, capture:   5 m / 0.5 = 10 s  -> capture at t = 10, hover to 11
//   leg 2 -> (3,4,2) yaw 90:           max(2 / 0.5, 90 / 45) = 4 s -> t = 15
//   leg 3 -> (3,4,2) yaw 270, capture: a pure 180 deg turn = 4 s -> capture at 19, done at 20
//   total distance 7 m.
#include <gtest/gtest.h>

#include <numbers>

#include "gs/sim/kinematics.h"

using gs::sim::KinematicsConfig;
using gs::sim::UavKinematics;
using gs::sim::Waypoint;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<Waypoint> polyline() {
  return {{{3, 4, 0}, 0.0, true}, {{3, 4, 2}, 90 * kDeg, false}, {{3, 4, 2}, 270 * kDeg, true}};
}
KinematicsConfig config() {
  KinematicsConfig c;
  c.speed = 0.5;
  c.yaw_rate = 45 * kDeg;
  c.sensing_time = 1.0;
  return c;
}
}  // namespace

TEST(Kinematics, PolylineTimeAndDistanceByHand) {
  UavKinematics uav(config(), gs::sim::UavPose{});
  uav.setPath(polyline());
  const auto events = uav.runToEnd();
  EXPECT_TRUE(uav.idle());
  EXPECT_NEAR(uav.simTime(), 20.0, 1e-9);
  EXPECT_NEAR(uav.distanceFlown(), 7.0, 1e-9);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_NEAR(events[0].time, 10.0, 1e-9);
  EXPECT_TRUE(events[0].pose.position.isApprox(Eigen::Vector3d(3, 4, 0)));
  EXPECT_NEAR(events[1].time, 19.0, 1e-9);
  EXPECT_NEAR(std::abs(gs::sim::angleDifference(events[1].pose.yaw, -90 * kDeg)), 0.0, 1e-9);
  EXPECT_FALSE(events[0].en_route);
}

TEST(Kinematics, FixedStepsGiveTheSameTimesAndMidLegState) {
  UavKinematics uav(config(), gs::sim::UavPose{});
  uav.setPath(polyline());
  std::vector<gs::sim::CaptureEvent> events;
  bool checked_mid_leg = false;
  for (int i = 0; i < 100; ++i) {  // 0.3 s steps do not land on phase boundaries
    auto e = uav.step(0.3);
    events.insert(events.end(), e.begin(), e.end());
    if (std::abs(uav.simTime() - 12.0) < 1e-9) {
      // 1 s into leg 2: 0.5 m up, yaw at 45 deg, 5.5 m flown.
      EXPECT_NEAR(uav.pose().position.z(), 0.5, 1e-9);
      EXPECT_NEAR(uav.pose().yaw, 45 * kDeg, 1e-9);
      EXPECT_NEAR(uav.distanceFlown(), 5.5, 1e-9);
      checked_mid_leg = true;
    }
  }
  EXPECT_TRUE(checked_mid_leg);
  EXPECT_NEAR(uav.simTime(), 30.0, 1e-9);  // idle time still advances the clock
  EXPECT_NEAR(uav.distanceFlown(), 7.0, 1e-9);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_NEAR(events[0].time, 10.0, 1e-9);
  EXPECT_NEAR(events[1].time, 19.0, 1e-9);
}

TEST(Kinematics, CapturesEveryDMetres) {
  KinematicsConfig c = config();
  c.capture_every_m = 2.0;
  UavKinematics uav(c, gs::sim::UavPose{});
  uav.setPath(polyline());
  const auto events = uav.runToEnd();
  // En route at 2 m (t = 4) and 4 m (t = 8) of leg 1, then the two waypoint captures.
  ASSERT_EQ(events.size(), 4u);
  EXPECT_TRUE(events[0].en_route);
  EXPECT_NEAR(events[0].time, 4.0, 1e-9);
  EXPECT_TRUE(events[0].pose.position.isApprox(Eigen::Vector3d(1.2, 1.6, 0)));
  EXPECT_NEAR(events[1].time, 8.0, 1e-9);
  EXPECT_NEAR(events[2].time, 10.0, 1e-9);
  EXPECT_NEAR(events[3].time, 19.0, 1e-9);
  EXPECT_NEAR(uav.simTime(), 20.0, 1e-9);  // flying captures do not stop the UAV
}

TEST(Kinematics, NewPathReplacesTheRest) {
  UavKinematics uav(config(), gs::sim::UavPose{});
  uav.setPath(polyline());
  uav.step(4.0);  // 2 m along leg 1
  uav.setPath({{{1.2, 1.6, 3}, 0.0, false}});
  uav.runToEnd();
  EXPECT_NEAR(uav.simTime(), 4.0 + 3.0 / 0.5, 1e-9);
  EXPECT_NEAR(uav.distanceFlown(), 5.0, 1e-9);
  EXPECT_TRUE(uav.pose().position.isApprox(Eigen::Vector3d(1.2, 1.6, 3)));
}

// Holds (the station's separation waits) add hover after the sensing time: a 3 s hold at the
// first capture and a 2.5 s hold at the non-capture waypoint make the polyline 5.5 s longer,
// and the UAV stays put during them.
TEST(Kinematics, HoldsHoverAfterSensing) {
  std::vector<Waypoint> path = polyline();
  path[0].hold_s = 3.0;
  path[1].hold_s = 2.5;
  UavKinematics uav(config(), gs::sim::UavPose{});
  uav.setPath(path);
  uav.step(12.5);  // captured at 10, sensing to 11, holding to 14
  EXPECT_NEAR((uav.pose().position - Eigen::Vector3d(3, 4, 0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(uav.nextWaypoint(), 0u);
  uav.step(1.5);
  EXPECT_EQ(uav.nextWaypoint(), 1u);
  const auto events = uav.runToEnd();
  EXPECT_NEAR(uav.simTime(), 25.5, 1e-9);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NEAR(events[0].time, 24.5, 1e-9);  // the second capture, 5.5 s later than without
  EXPECT_NEAR(uav.distanceFlown(), 7.0, 1e-9);
}
