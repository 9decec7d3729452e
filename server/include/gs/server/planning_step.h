#pragma once
// PlanningStep: when to plan, the planner on the map, and deconflicted plans out to the fleet
// (DESIGN.md "Inside the station"). One call per clock tick:
//   replanning policy (who is idle or drained, paper §IV-D) ─▶ MissionPlanner on the settled
//   map with the blocks changed since the last round ─▶ FleetSeparation (issue 20) ─▶
//   PathAssignments through the FleetLink, and the round kept for the views.
//
// step() runs on the clock's thread; the read accessors may be called from any thread.

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gs/server/event_bus.h"
#include "gs/server/fleet_link.h"
#include "gs/server/fleet_registry.h"
#include "gs/server/fleet_separation.h"
#include "gs/server/map_pipeline.h"
#include "gs/server/mission_config.h"
#include "gs/server/thread_pool.h"

namespace gs::planner {
class MissionPlanner;
struct FleetPlan;
struct MissionPlannerConfig;
}  // namespace gs::planner

namespace gs::server {

// The scenario's planner parameters as the planner's config (Table I names).
planner::MissionPlannerConfig plannerConfig(const MissionConfig& mission);
// The planner's check of that config (planner::validate): gsd refuses to start on an error.
protocol::Status validatePlannerConfig(const MissionConfig& mission);

struct PlanningStats {
  uint64_t replans = 0;
  std::vector<double> planning_ms;
  // [ms] summed over the rounds, per planner stage (FleetPlan::ms_by_stage): where planning
  // time goes, for benchmarks and the issue of planning scale. Not checkpointed.
  std::map<std::string, double> stage_ms_total;
  size_t ises_reachable = 0, ises_unreachable = 0;
  // The last round's unreachable ISEs by why (planner::FleetPlan): no pose in the known free
  // space, a pose but no path from any UAV, given up after visits, dead ends or refusals.
  size_t ises_no_pose = 0, ises_no_path = 0, ises_given_up = 0;
  uint64_t exploration_plans = 0;  // paths to a frontier sent (no surface seen, or no pose)
  uint64_t planning_errors = 0;    // rounds that failed (logged; the UAVs kept their plans)
};

class PlanningStep {
 public:
  PlanningStep(const MissionConfig& config, FleetRegistry* fleet, MapPipeline* map,
               EventBus* events);
  ~PlanningStep();
  PlanningStep(const PlanningStep&) = delete;
  PlanningStep& operator=(const PlanningStep&) = delete;

  void setFleetLink(FleetLink* link) { link_ = link; }

  // Plans for every UAV that needs it and sends the plans; true when the mission is complete
  // (every UAV idle, nothing new mapped, no reachable ISE left).
  bool step(double sim_time_s);
  // Lockstep with planning time charged: every UAV hovered `hold_s` from `t_s`.
  void delayAll(double t_s, double hold_s);

  PlanningStats stats() const;
  // Resume: the counters of the mission before the crash (checkpoint.json "counters").
  void restoreStats(const PlanningStats& stats);
  nlohmann::json lastRound() const;  // viewpoints, clusters, stage times of the newest round
  nlohmann::json separationJson() const;
  // The planner's memory of earlier rounds (planner::PlannerMemory) for the checkpoint, and
  // back: {"visits": [[x, y, z, n], ...], "dead_ends", "refusals", "explored": [[x, y, z]],
  // "swept"}. restoreMemory checks every entry and changes nothing on a bad one.
  nlohmann::json memoryJson() const;
  protocol::Status restoreMemory(const nlohmann::json& memory);

 private:
  void publish(const planner::FleetPlan& plan, double sim_time_s);

  FleetRegistry* fleet_;
  MapPipeline* map_;
  EventBus* events_;
  FleetLink* link_ = nullptr;

  std::unique_ptr<ThreadPool> pool_;
  std::unique_ptr<planner::MissionPlanner> planner_;

  mutable std::mutex mutex_;  // guards what follows (taken before the fleet's lock)
  std::unique_ptr<FleetSeparation> separation_;
  PlanningStats stats_;
  nlohmann::json last_round_ = nlohmann::json::object();
  uint64_t next_plan_id_ = 1;
};

}  // namespace gs::server
