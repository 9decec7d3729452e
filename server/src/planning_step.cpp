#include "gs/server/planning_step.h"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "gs/planner/mission_planner.h"

namespace gs::server {
namespace {

using nlohmann::json;

json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// A UAV is idle once it reports idle having received our newest plan for it (or finished its
// start-up sweep before any plan).
bool idleOnNewestPlan(const UavRecord& r) {
  return r.state_received && r.state.status == protocol::UavStatus::kIdle &&
         r.state.plan_id == r.plan_id;
}

json roundJson(const planner::FleetPlan& plan, double sim_time_s) {
  json vps = json::array();
  for (const auto& v : plan.viewpoints) {
    vps.push_back({{"position", vec3(v.pose.position_W)},
                   {"yaw", v.pose.yaw},
                   {"cluster", v.cluster},
                   {"ises_seen", v.ises_seen}});
  }
  json cls = json::array();
  for (const auto& c : plan.clusters) {
    cls.push_back({{"id", c.id}, {"gain", c.gain}, {"viewpoints", c.viewpoints}, {"uav", c.uav}});
  }
  json stages = json::object();
  for (const auto& [name, ms] : plan.ms_by_stage) stages[name] = ms;
  return {{"t", sim_time_s},      {"ises", plan.ises}, {"ises_unreachable", plan.ises_unreachable},
          {"viewpoints", vps},    {"clusters", cls},   {"ms", plan.ms_total},
          {"ms_by_stage", stages}};
}

}  // namespace

planner::MissionPlannerConfig plannerConfig(const MissionConfig& mc) {
  const auto& s = mc.scenario;
  planner::MissionPlannerConfig c;
  c.viewpoints.delta_pose = s.planner.delta_pose;
  c.viewpoints.merge_distance = s.planner.aggregation_eps;
  c.viewpoints.merge_angle_deg = s.planner.aggregation_angle_deg;
  c.viewpoints.frontier_shift = s.planner.frontier_shift;
  c.viewpoints.camera =
      planner::CameraModel::fromPinhole(s.camera.width, s.camera.height, s.camera.fx, s.camera.fy,
                                        s.camera.min_range, s.camera.max_range);
  c.clustering.d_v = s.planner.d_v;
  c.clustering.d_v_max = s.planner.d_v_max;
  c.lambda_tc = s.planner.lambda_tc;
  c.lambda_ic = s.planner.lambda_ic;
  c.replan.replan_fraction = s.planner.replan_fraction;
  c.map_view.collision_radius = s.uav.collision_radius;
  c.map_view.unknown_clearance = s.uav.unknownClearance();
  c.map_view.min_altitude = s.bounds.min.z() + s.uav.min_altitude;
  c.map_view.bounds.min = s.bounds.min;
  c.map_view.bounds.max = s.bounds.max;
  c.algorithm = mc.planner;
  c.horizon_clusters = s.planner.horizon_clusters;
  c.max_visits_per_ise = s.planner.max_visits_per_ise;
  c.fleet_allocation = s.planner.fleet_allocation;
  c.first_cluster = s.planner.first_cluster;
  c.min_member_ises = s.planner.min_member_ises;
  c.explore_without_surface = s.planner.explore;
  c.seed = mc.seed;
  return c;
}

protocol::Status validatePlannerConfig(const MissionConfig& mission) {
  const planner::Status s = planner::validate(plannerConfig(mission));
  if (s.ok()) return std::nullopt;
  return protocol::makeError("planner", s.message);
}

PlanningStep::PlanningStep(const MissionConfig& config, FleetRegistry* fleet, MapPipeline* map,
                           EventBus* events)
    : fleet_(fleet), map_(map), events_(events) {
  pool_ = std::make_unique<ThreadPool>(std::max(1, config.planner_threads));
  planner_ =
      std::make_unique<planner::MissionPlanner>(plannerConfig(config), pool_->asParallelFor());
  FleetSeparationConfig sep;
  sep.enabled = config.scenario.uav.separation;
  sep.free_running = config.clock == ClockMode::kFreeRunning;
  sep.separation.min_separation = config.scenario.uav.minSeparation();
  sep.separation.hard_separation = 2.0 * config.scenario.uav.collision_radius;
  separation_ = std::make_unique<FleetSeparation>(config.scenario, sep);
}

PlanningStep::~PlanningStep() = default;

bool PlanningStep::step(double sim_time_s) {
  std::vector<planner::UavPlanningInput> inputs;
  bool any_needs = false, all_idle = true, all_stale = true;
  const uint64_t frames_integrated = map_->counts().integrated;
  map_->read([&](const mapping::Mapper& mapper) {
    fleet_->read([&](const UavRegistry& registry) {
      for (uint32_t id : registry.activeIds()) {
        const auto* r = registry.find(id);
        planner::UavPlanningInput in;
        in.id = id;
        in.pose.position_W = r->state.T_W_B.translation;
        in.pose.yaw = yawOf(r->state.T_W_B.rotation);
        in.scheduled_ises = r->scheduled_ises;
        const bool idle = idleOnNewestPlan(*r);
        const bool drained =
            !r->scheduled_ises.empty() && planner_->shouldReplan(r->scheduled_ises, mapper.ises());
        // An idle UAV that was given nothing is asked again only once the map has changed.
        const bool stale =
            idle && r->plan_id != 0 && r->plan.empty() && frames_integrated == r->frames_at_plan;
        in.needs_plan = (idle && !stale) || drained;
        in.finished_plan = idle && r->plan_id != 0 && !r->plan.empty();
        all_idle = all_idle && idle;
        all_stale = all_stale && stale;
        any_needs = any_needs || in.needs_plan;
        inputs.push_back(std::move(in));
      }
    });
  });
  // No live UAV: nothing was done, so nothing is complete (the clock waits for a rejoin).
  if (inputs.empty()) return false;
  // Every UAV idle with nothing to do and nothing new mapped: no reachable work is left.
  if (!any_needs) return all_idle && all_stale;

  std::vector<uint32_t> asking;
  for (const auto& in : inputs) {
    if (in.needs_plan) asking.push_back(in.id);
  }
  std::vector<planner::KeepOut> keep_out;
  {
    std::lock_guard lock(mutex_);  // before the fleet's lock, as in publish()
    fleet_->read([&](const UavRegistry& registry) {
      keep_out = separation_->keepOuts(registry, sim_time_s, asking);
    });
  }
  // Exclusive: the planner takes the changed-block list, and integration must not change the
  // map under a running round.
  const planner::FleetPlan plan =
      map_->update([&](const mapping::Mapper& mapper, const auto& changed) {
        planner_->mapChanged(changed);
        return planner_->plan(mapper, inputs, keep_out);
      });
  if (!plan.status.ok()) {
    uint64_t n = 0;
    {
      std::lock_guard lock(mutex_);
      n = ++stats_.planning_errors;
    }
    if ((n & (n - 1)) == 0) {  // the 1st, 2nd, 4th, ... so a failing planner cannot flood the log
      spdlog::error("t={:.1f}s planning round failed ({} so far): {}; the UAVs keep their plans",
                    sim_time_s, n, plan.status.message);
    }
    return false;
  }
  {
    std::lock_guard lock(mutex_);
    ++stats_.replans;
    stats_.planning_ms.push_back(plan.ms_total);
    for (const auto& [stage, ms] : plan.ms_by_stage) stats_.stage_ms_total[stage] += ms;
    stats_.ises_unreachable = plan.ises_unreachable;
    stats_.ises_reachable = plan.ises - plan.ises_unreachable;
    stats_.ises_no_pose = plan.ises_no_pose;
    stats_.ises_no_path = plan.ises_unreached;
    stats_.ises_given_up = plan.ises_given_up;
  }
  bool any_work = false;
  std::string per_uav;
  uint64_t exploring = 0;
  for (const auto& p : plan.paths) {
    any_work = any_work || !p.waypoints.empty();
    exploring += p.exploring ? 1 : 0;
    per_uav += " uav" + std::to_string(p.id) + ":" + std::to_string(p.clusters.size()) + "c/" +
               std::to_string(p.waypoints.size()) + "w(a" + std::to_string(p.allocated_clusters) +
               ",r" + std::to_string(p.reachable_clusters) + (p.blocked ? ",blocked" : "") +
               (p.recovery_sweep ? ",sweep" : "") + (p.exploring ? ",explore" : "") + ")";
  }
  if (exploring > 0) {
    std::lock_guard lock(mutex_);
    stats_.exploration_plans += exploring;
  }
  const bool complete = all_idle && plan.nothing_left && !any_work && !inputs.empty();
  if (!complete) publish(plan, sim_time_s);
  spdlog::info(
      "t={:.1f}s plan #{}: {} ISEs ({} unreachable: {} no pose, {} no path, {} given up; {} "
      "held), {} viewpoints, {} clusters, {:.0f} ms;{}",
      sim_time_s, stats().replans, plan.ises, plan.ises_unreachable, plan.ises_no_pose,
      plan.ises_unreached, plan.ises_given_up, plan.ises_held, plan.viewpoints.size(),
      plan.clusters.size(), plan.ms_total, per_uav);
  return complete;
}

namespace {

bool anyLost(const UavRegistry& registry) {
  for (const auto& [id, _] : registry.distancesFlown()) {
    const auto* r = registry.find(id);
    if (r != nullptr && r->lost) return true;
  }
  return false;
}

}  // namespace

void PlanningStep::publish(const planner::FleetPlan& plan, double sim_time_s) {
  json plan_summary = json::array();
  std::vector<protocol::PathAssignment> out;
  const uint64_t frames_integrated = map_->counts().integrated;
  {
    std::lock_guard lock(mutex_);
    fleet_->write([&](UavRegistry& registry) {
      for (const auto& path : plan.paths) {
        auto* r = registry.find(path.id);
        if (!r || r->lost) continue;
        // Kept apart in time from the plans already sent; a plan that cannot be is not sent.
        std::vector<planner::PlannedWaypoint> waypoints = path.waypoints;
        bool shortened = false;
        // A plan the check shortens to nothing is refused too: sent empty, it would read as
        // "given nothing" and end the mission with the planner's work left undone.
        if (!separation_->deconflict(path.id, registry, sim_time_s, &waypoints, &shortened) ||
            (waypoints.empty() && !path.waypoints.empty())) {
          // Kept its previous plan. If that plan is finished, this round counted its visits:
          // they must not be counted again at the next round (max_visits_per_ise).
          if (idleOnNewestPlan(*r)) r->scheduled_ises.clear();
          // Live UAVs move on, so a refusal for them is a wait; a lost UAV stays where it was
          // last seen, and what only a pose beside it sees must be given up in the end.
          if (anyLost(registry)) planner_->planRefused(path.scheduled_ises);
          continue;
        }
        separation_->planSent(path.id, *r, sim_time_s, waypoints);
        protocol::PathAssignment pa;
        pa.uav_id = path.id;
        pa.plan_id = next_plan_id_++;
        for (const auto& w : waypoints) {
          pa.waypoints.push_back({w.position_W, w.yaw, w.capture, w.hold_s});
        }
        r->plan_id = pa.plan_id;
        r->plan = pa.waypoints;
        r->clusters = path.clusters;
        // A shortened plan does not fly to every viewpoint its ISEs were scheduled for; they
        // must not count as visited when it ends (max_visits_per_ise), so it schedules none.
        r->scheduled_ises = shortened ? std::vector<Eigen::Vector3i>{} : path.scheduled_ises;
        r->frames_at_plan = frames_integrated;
        plan_summary.push_back({{"uav", path.id},
                                {"plan_id", pa.plan_id},
                                {"clusters", path.clusters},
                                {"waypoints", pa.waypoints.size()},
                                {"length_m", path.length_m},
                                {"utility", path.utility}});
        out.push_back(std::move(pa));
      }
    });
    last_round_ = roundJson(plan, sim_time_s);
  }
  for (const auto& pa : out) {
    if (!link_) break;
    if (auto e = link_->sendPlan(pa)) spdlog::error("plan for UAV {}: {}", pa.uav_id, e->message());
  }
  if (events_) {
    events_->publish("plan", {{"t", sim_time_s}, {"uavs", plan_summary}, {"ms", plan.ms_total}});
  }
}

void PlanningStep::delayAll(double t_s, double hold_s) {
  std::lock_guard lock(mutex_);
  separation_->delayAll(t_s, hold_s);
}

void PlanningStep::restoreStats(const PlanningStats& stats) {
  std::lock_guard lock(mutex_);
  stats_.replans = stats.replans;
  stats_.planning_ms = stats.planning_ms;
  stats_.exploration_plans = stats.exploration_plans;
  stats_.planning_errors = stats.planning_errors;
}

PlanningStats PlanningStep::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

json PlanningStep::lastRound() const {
  std::lock_guard lock(mutex_);
  return last_round_;
}

json PlanningStep::separationJson() const {
  std::lock_guard lock(mutex_);
  return separation_->statsJson();
}

}  // namespace gs::server

namespace gs::server {
namespace {

json countsJson(const std::vector<std::pair<mapping::GlobalVoxelIndex, int>>& counts) {
  json out = json::array();
  for (const auto& [v, n] : counts) out.push_back({v.x(), v.y(), v.z(), n});
  return out;
}

json indicesJson(const std::vector<mapping::Index3>& indices) {
  json out = json::array();
  for (const auto& v : indices) out.push_back({v.x(), v.y(), v.z()});
  return out;
}

// [[x, y, z(, n)], ...] of ints: `with_count` entries have a fourth, positive element.
protocol::Status readEntries(const json& memory, const char* key, bool with_count,
                             std::vector<std::pair<mapping::Index3, int>>* out) {
  const auto it = memory.find(key);
  if (it == memory.end()) return std::nullopt;
  const std::string field = std::string("planner_memory.") + key;
  if (!it->is_array()) return protocol::makeError(field, "must be an array");
  if (it->size() > 10'000'000) return protocol::makeError(field, "too many entries");
  const size_t arity = with_count ? 4 : 3;
  for (const auto& e : *it) {
    if (!e.is_array() || e.size() != arity) {
      return protocol::makeError(field, "entries must be arrays of " + std::to_string(arity));
    }
    for (const auto& x : e) {
      if (!x.is_number_integer() || x.get<int64_t>() < -(int64_t{1} << 30) ||
          x.get<int64_t>() > (int64_t{1} << 30)) {
        return protocol::makeError(field, "entries must be integers within ±2^30");
      }
    }
    const int n = with_count ? e[3].get<int>() : 1;
    if (n < 1) return protocol::makeError(field, "counts must be >= 1");
    out->push_back({mapping::Index3(e[0].get<int>(), e[1].get<int>(), e[2].get<int>()), n});
  }
  return std::nullopt;
}

}  // namespace

json PlanningStep::memoryJson() const {
  const planner::PlannerMemory m = planner_->memory();
  return {{"visits", countsJson(m.visits)},
          {"dead_ends", countsJson(m.dead_ends)},
          {"refusals", countsJson(m.refusals)},
          {"explored", indicesJson(m.explored)},
          {"swept", indicesJson(m.swept)}};
}

protocol::Status PlanningStep::restoreMemory(const json& memory) {
  if (!memory.is_object()) return protocol::makeError("planner_memory", "must be an object");
  std::vector<std::pair<mapping::Index3, int>> visits, dead_ends, refusals, explored, swept;
  for (auto [key, counted, out] :
       {std::tuple{"visits", true, &visits}, std::tuple{"dead_ends", true, &dead_ends},
        std::tuple{"refusals", true, &refusals}, std::tuple{"explored", false, &explored},
        std::tuple{"swept", false, &swept}}) {
    if (auto e = readEntries(memory, key, counted, out)) return e;
  }
  planner::PlannerMemory m;
  m.visits = std::move(visits);
  m.dead_ends = std::move(dead_ends);
  m.refusals = std::move(refusals);
  for (const auto& [v, _] : explored) m.explored.push_back(v);
  for (const auto& [v, _] : swept) m.swept.push_back(v);
  planner_->restoreMemory(m);
  return std::nullopt;
}

}  // namespace gs::server
