// Separation in time: the station's prediction of a plan's timing, exact closest approaches of
// two trajectories, and hover-waits that keep UAVs apart (issue 20).
#include "gs/planner/separation.h"

#include <gtest/gtest.h>

#include <numbers>

namespace gs::planner {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

MotionModel model() { return {0.5, 45 * kDeg, 1.0}; }

// Smallest distance of the two trajectories sampled every 10 ms over [t0, t1].
double sampledMin(const Trajectory& a, const Trajectory& b, double t0, double t1) {
  double best = 1e9;
  for (double t = t0; t <= t1; t += 0.01) best = std::min(best, (a.at(t) - b.at(t)).norm());
  return best;
}

// The timing of tests/sim_clients/test_kinematics.cpp's polyline, worked out by hand there:
// capture at 10 s, sensing to 11, a 4 s climb-and-turn to 15, a 4 s turn in place, capture at
// 19, done at 20. The station must predict what uav-sim flies.
TEST(Trajectory, PredictsTheSimulatorsTiming) {
  const std::vector<PlannedWaypoint> wps = {{{3, 4, 0}, 0.0, true, 0.0},
                                            {{3, 4, 2}, 90 * kDeg, false, 0.0},
                                            {{3, 4, 2}, 270 * kDeg, true, 0.0}};
  const Trajectory t = Trajectory::fromPlan({0, 0, 0}, 0.0, 100.0, wps, model());
  EXPECT_DOUBLE_EQ(t.startTime(), 100.0);
  EXPECT_NEAR(t.endTime(), 120.0, 1e-9);
  EXPECT_TRUE(t.at(105.0).isApprox(Eigen::Vector3d(1.5, 2.0, 0.0)));
  EXPECT_TRUE(t.at(110.5).isApprox(Eigen::Vector3d(3, 4, 0)));
  EXPECT_TRUE(t.at(113.0).isApprox(Eigen::Vector3d(3, 4, 1)));
  EXPECT_TRUE(t.at(50.0).isApprox(Eigen::Vector3d(0, 0, 0)));   // before: at the start
  EXPECT_TRUE(t.at(500.0).isApprox(Eigen::Vector3d(3, 4, 2)));  // after: hovering at the end
  // A hold adds hover after the sensing time.
  std::vector<PlannedWaypoint> held = wps;
  held[0].hold_s = 3.0;
  const Trajectory h = Trajectory::fromPlan({0, 0, 0}, 0.0, 100.0, held, model());
  EXPECT_NEAR(h.endTime(), 123.0, 1e-9);
  EXPECT_TRUE(h.at(113.5).isApprox(Eigen::Vector3d(3, 4, 0)));
}

// Planning time charged to the clock: every UAV hovers, so its trajectory is delayed.
TEST(Trajectory, DelayedInsertsAHover) {
  const Trajectory t = Trajectory::fromPlan({0, 0, 0}, 0.0, 0.0, {{{{4, 0, 0}, 0.0, false, 0}}},
                                            model());  // 8 s
  const Trajectory d = t.delayed(2.0, 3.0);
  EXPECT_NEAR(d.endTime(), 11.0, 1e-12);
  EXPECT_TRUE(d.at(1.0).isApprox(t.at(1.0)));
  EXPECT_TRUE(d.at(4.0).isApprox(Eigen::Vector3d(1, 0, 0)));  // hovering at 1 m
  EXPECT_TRUE(d.at(7.0).isApprox(t.at(4.0)));
  EXPECT_TRUE(d.at(20.0).isApprox(Eigen::Vector3d(4, 0, 0)));
  EXPECT_NEAR(t.delayed(9.0, 3.0).endTime(), 8.0, 1e-12);  // after its end: nothing to delay
}

TEST(ClosestApproach, CrossingPathsMeetAtTheCrossing) {
  const Trajectory a =
      Trajectory::fromPlan({-5, 0, 2}, 0.0, 0.0, {{{{5, 0, 2}, 0.0, false, 0}}}, model());
  const Trajectory b = Trajectory::fromPlan({0, -5, 2}, 90 * kDeg, 0.0,
                                            {{{{0, 5, 2}, 90 * kDeg, false, 0}}}, model());
  const Approach ap = closestApproach(a, b, 0.0, 2.0);
  EXPECT_NEAR(ap.distance, 0.0, 1e-9);
  EXPECT_NEAR(ap.t, 10.0, 1e-9);
  // |r(t)| = sqrt(2)·0.5·|10 - t| < 2 from t = 10 - 2·sqrt(2).
  EXPECT_NEAR(ap.first_below_t, 10.0 - 2.0 * std::sqrt(2.0), 1e-9);
  // One of them hovering after its end: the approach is to where it hovers.
  const Trajectory parked = Trajectory::hover({0, 1, 2}, 0.0);
  EXPECT_NEAR(closestApproach(a, parked, 0.0, 2.0).distance, 1.0, 1e-9);
  EXPECT_NEAR(closestApproach(a, parked, 12.0, 2.0).distance, std::hypot(1.0, 1.0), 1e-9);
}

// Two UAVs whose shortest paths cross: the later plan waits until the first has passed, and
// the two keep the separation at every instant (sampled at 10 ms, independently of the exact
// approach the resolution uses).
TEST(Separate, CrossingPlansKeepApartByWaiting) {
  const Trajectory first = Trajectory::fromPlan(
      {-6, 0, 2}, 0.0, 0.0, {{{{6, 0, 2}, 0.0, true, 0}, {{6, 3, 2}, 0.0, true, 0}}}, model());
  std::vector<PlannedWaypoint> wps = {{{0, -6, 2}, 90 * kDeg, true, 0.0},
                                      {{0, 6, 2}, 90 * kDeg, true, 0.0}};
  const std::vector<PlannedWaypoint> original = wps;
  const Eigen::Vector3d start(0, -8, 2);
  const SeparationConfig config;  // 2.5 m
  ASSERT_LT(
      closestApproach(Trajectory::fromPlan(start, 90 * kDeg, 0.0, wps, model()), first, 0.0, 2.5)
          .distance,
      2.0);  // unresolved they would collide
  const SeparationResult r = separate(start, 90 * kDeg, 0.0, &wps, {&first, 1}, model(), config);
  ASSERT_TRUE(r.ok);
  EXPECT_GT(r.waited_s, 0.0);
  EXPECT_EQ(r.dropped_waypoints, 0);
  EXPECT_GE(r.min_separation_m, config.min_separation);
  const Trajectory second = Trajectory::fromPlan(start, 90 * kDeg, 0.0, wps, model());
  EXPECT_GE(sampledMin(first, second, 0.0, second.endTime() + 10.0), config.min_separation - 1e-6);
  // The path itself is unchanged: same positions in the same order, only holds added.
  ASSERT_EQ(wps.size(), original.size());
  for (std::size_t i = 0; i < wps.size(); ++i) EXPECT_EQ(wps[i].position_W, original[i].position_W);
}

// A UAV parked on the way: waiting never helps, so the plan is shortened to end before it.
TEST(Separate, PlanEndsBeforeAParkedUav) {
  const Trajectory parked = Trajectory::hover({0, 0, 2}, 0.0);
  std::vector<PlannedWaypoint> wps = {
      {{-4, 0, 2}, 0.0, true, 0.0}, {{4, 0, 2}, 0.0, true, 0.0}, {{8, 0, 2}, 0.0, true, 0.0}};
  const SeparationResult r =
      separate({-8, 0, 2}, 0.0, 0.0, &wps, {&parked, 1}, model(), SeparationConfig());
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(wps.size(), 1u);
  EXPECT_EQ(r.dropped_waypoints, 2);
  EXPECT_EQ(wps[0].position_W, Eigen::Vector3d(-4, 0, 2));
  EXPECT_GE(r.min_separation_m, 2.5);
}

// Already too close (e.g. neighbours at the start): moving away is fine, closer is not.
TEST(Separate, CloseNeighboursMayOnlyMoveApart) {
  const Trajectory other = Trajectory::hover({0, 0, 2}, 0.0);
  std::vector<PlannedWaypoint> away = {{{-6, 0, 2}, 0.0, true, 0.0}};
  EXPECT_TRUE(separate({-2, 0, 2}, 0.0, 0.0, &away, {&other, 1}, model(), SeparationConfig()).ok);
  EXPECT_EQ(away.size(), 1u);
  std::vector<PlannedWaypoint> closer = {{{-1, 0.5, 2}, 0.0, true, 0.0}};
  const SeparationResult r =
      separate({-2, 0, 2}, 0.0, 0.0, &closer, {&other, 1}, model(), SeparationConfig());
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(closer.empty());  // stays where it is
}

// Neighbours 2.2 m apart (closer than the 2.5 m wanted): a plan may take them down to the
// 2 m floor, not below, whichever of the pair plans.
TEST(Separate, CloseNeighboursKeepTheHardFloor) {
  const Trajectory other = Trajectory::hover({0, 0, 2}, 0.0);
  SeparationConfig config;                                                // 2.5 m wanted, 2 m floor
  std::vector<PlannedWaypoint> past = {{{-2.05, 3, 2}, 0.0, true, 0.0}};  // passes at 2.05 m
  std::vector<PlannedWaypoint> too_near = {{{-1.5, 3, 2}, 0.0, true, 0.0}};
  const Eigen::Vector3d start(-2.05, -1.0, 2);  // 2.28 m away
  ASSERT_TRUE(separate(start, 0.0, 0.0, &past, {&other, 1}, model(), config).ok);
  EXPECT_EQ(past.size(), 1u);
  ASSERT_TRUE(separate(start, 0.0, 0.0, &too_near, {&other, 1}, model(), config).ok);
  EXPECT_TRUE(too_near.empty());  // would pass at 1.5 m: stays
}

// No other UAV: the plan is returned as it came.
TEST(Separate, AloneNothingChanges) {
  std::vector<PlannedWaypoint> wps = {{{1, 2, 3}, 0.5, true, 0.0}};
  const SeparationResult r = separate({0, 0, 3}, 0.0, 5.0, &wps, {}, model(), SeparationConfig());
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.waited_s, 0.0);
  EXPECT_EQ(wps.size(), 1u);
}

}  // namespace
}  // namespace gs::planner
