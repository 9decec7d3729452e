#pragma once
// FleetSeparation: the part of the planning step that keeps UAVs apart in time (issue 20).
// It knows each UAV's predicted trajectory (the plan it was sent, timed as uav-sim flies it:
// planner/separation.h) and, before a new plan goes out, adds the hover-waits (or shortens
// the plan) that keep it min_separation from every other UAV's trajectory. A plan that cannot
// be made safe is not sent: the UAV keeps the plan the others were checked against.
//
// Lockstep: trajectories are anchored where and when each plan was sent, which is exactly
// where the UAV starts flying it; planning time charged to the clock (ClockTick::hold_ns)
// delays every trajectory the same way. Free-running: a plan reaches its UAV some wall time
// after it was made, so the others are re-anchored at their last reported state (position and
// next waypoint); the separation's margin covers what that cannot know.
#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "gs/planner/separation.h"
#include "gs/protocol/scenario.h"
#include "gs/server/uav_registry.h"

namespace gs::server {

// Heading [rad] of a body frame: the angle of its x axis in the world's x-y plane.
double yawOf(const Eigen::Quaterniond& q_W_B);

struct FleetSeparationConfig {
  bool enabled = true;
  bool free_running = false;
  planner::SeparationConfig separation;
};

class FleetSeparation {
 public:
  FleetSeparation(const protocol::Scenario& scenario, const FleetSeparationConfig& config);

  // Makes `waypoints` (the plan for UAV `id`, starting now from its reported state) safe
  // against every other registered UAV. false: refused, `waypoints` unchanged, do not send.
  // `shortened` (optional) tells whether trailing waypoints were dropped.
  bool deconflict(uint32_t id, const UavRegistry& registry, double now_s,
                  std::vector<planner::PlannedWaypoint>* waypoints, bool* shortened = nullptr);
  // Where the UAVs not in `asking` will stay a while, for the planner to route every leg of
  // the asking UAVs' plans around (planner::KeepOut): the hover at the end of each one's
  // predicted trajectory, and where each lost UAV was last seen. Empty when disabled.
  std::vector<planner::KeepOut> keepOuts(const UavRegistry& registry, double now_s,
                                         std::span<const uint32_t> asking) const;
  // The plan was sent: its trajectory is what the next plans are checked against.
  void planSent(uint32_t id, const UavRecord& r, double now_s,
                const std::vector<planner::PlannedWaypoint>& waypoints);
  // Every UAV hovers `duration_s` from `t_s` (lockstep, planning time charged to sim time).
  void delayAll(double t_s, double duration_s);

  nlohmann::json statsJson() const;  // waits, conflicts, shortened and refused plans

 private:
  planner::Trajectory predicted(const UavRecord& r, double now_s) const;

  FleetSeparationConfig config_;
  planner::MotionModel model_;
  std::map<uint32_t, planner::Trajectory> sent_;  // by UAV id, lockstep anchoring
  uint64_t plans_checked_ = 0, plans_waiting_ = 0, plans_shortened_ = 0, plans_refused_ = 0;
  double waited_s_ = 0.0;
  double min_planned_separation_m_ = 1e300;
};

}  // namespace gs::server
