// Separation between UAVs in time (issue 20). Every plan the station sends is a trajectory it
// can predict: straight legs at nominal speed (the yaw turns while flying; a leg whose turn
// takes longer ends in a hover), sensing time at a capture waypoint, then the waypoint's hold.
// A new plan must keep min_separation from every other UAV's predicted trajectory at the same
// time, the other UAVs hovering where their plans end.
//
// Design: hover-waits, in priority of issue. Plans already sent are kept; a new plan waits
// (holds at the waypoint before the leg of its first conflict, or at its start) until the other
// UAV has passed, and a plan whose end point lies on another UAV's way is shortened. Why:
// waiting changes neither the path (already checked against the map) nor the other UAVs'
// plans, so no re-validation or cascade of replans; it is what a UAV can do anywhere, and a
// pair of UAVs always separates by time because the earlier plan never waits for the later
// one. Re-routing would need time-aware roadmap searches; waits are cheap (µs per check) and
// measured missions lose little time to them (docs/EXPERIMENTS.md).
//
// Units: metres, seconds of sim time, radians; world frame.
#pragma once

#include <span>
#include <vector>

#include "gs/planner/common.h"
#include "gs/planner/mission_planner.h"

namespace gs::planner {

struct MotionModel {
  double speed = 0.5;             // [m/s] Table I
  double yaw_rate = 0.785398163;  // [rad/s] 45 deg/s
  double sensing_time = 1.0;      // [s] hover per capture
};

// Piecewise-linear position over time; before the first knot the UAV is at the first knot's
// position, after the last it hovers at the last knot's.
class Trajectory {
 public:
  struct Knot {
    double t = 0.0;
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
    int waypoint = -1;  // the waypoint reached (or hovered at) at this knot; -1 = the start
  };

  static Trajectory hover(const Eigen::Vector3d& p_W, double t0);
  // The UAV at (start_W, start_yaw) starts flying `waypoints` at t0.
  static Trajectory fromPlan(const Eigen::Vector3d& start_W, double start_yaw, double t0,
                             std::span<const PlannedWaypoint> waypoints, const MotionModel& model);

  Eigen::Vector3d at(double t) const;
  // The same trajectory with a hover of `duration` inserted at time t (everything after t
  // happens `duration` later).
  Trajectory delayed(double t, double duration) const;
  double startTime() const { return knots_.front().t; }
  double endTime() const { return knots_.back().t; }  // from here on it hovers
  const std::vector<Knot>& knots() const { return knots_; }

 private:
  std::vector<Knot> knots_;  // never empty, times non-decreasing
};

// Closest approach of two trajectories over [t_from, inf): exact (piecewise linear), and the
// first time after t_from at which they are closer than `threshold` (inf if never).
struct Approach {
  double distance = 0.0;
  double t = 0.0;
  double first_below_t = 0.0;
};
Approach closestApproach(const Trajectory& a, const Trajectory& b, double t_from, double threshold);

struct SeparationConfig {
  // [m] centre to centre. 2 × collision radius plus a margin for what the prediction cannot
  // know (a UAV receiving its plan a step late, free-running clocks).
  double min_separation = 2.5;
  // [m] what must never be lost (2 × collision radius). A pair already closer than
  // min_separation when a plan is made (neighbouring starts) is held to this instead, or to
  // what it has if that is less: every plan of such a pair keeps the same floor, whoever plans.
  double hard_separation = 2.0;
  double wait_step = 1.0;        // [s] a hold grows by this much per conflict found
  double max_total_wait = 90.0;  // [s] beyond this the plan is shortened instead
  int max_iterations = 400;      // checks per plan (each costs µs)
};

struct SeparationResult {
  bool ok = false;              // waypoints (possibly fewer, with holds) keep the separation
  double waited_s = 0.0;        // holds added, summed
  int dropped_waypoints = 0;    // removed from the end
  double min_separation_m = 0;  // of the result against the others (inf: no others)
  int conflicts = 0;            // conflicts resolved
};

// Adds holds to `waypoints` (and drops trailing ones when waiting is not enough) so that the
// UAV flying them from (start_W, start_yaw) at t0 keeps config.min_separation from every
// trajectory of `others`. A pair already closer than that at t0 keeps hard_separation (or, if
// closer still, must not get closer). On
// failure (ok = false) `waypoints` is left unchanged: the caller keeps the UAV's previous plan,
// which the other plans were checked against.
SeparationResult separate(const Eigen::Vector3d& start_W, double start_yaw, double t0,
                          std::vector<PlannedWaypoint>* waypoints,
                          std::span<const Trajectory> others, const MotionModel& model,
                          const SeparationConfig& config);

}  // namespace gs::planner
