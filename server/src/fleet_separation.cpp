#include "gs/server/fleet_separation.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gs::server {

double yawOf(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

namespace {

std::vector<planner::PlannedWaypoint> toPlanned(std::span<const protocol::Waypoint> plan) {
  std::vector<planner::PlannedWaypoint> out;
  out.reserve(plan.size());
  for (const auto& w : plan) out.push_back({w.position_W, w.yaw_rad, w.capture, w.hold_s});
  return out;
}

}  // namespace

FleetSeparation::FleetSeparation(const protocol::Scenario& s, const FleetSeparationConfig& config)
    : config_(config) {
  model_.speed = s.uav.speed;
  model_.yaw_rate = s.uav.yaw_rate_deg * std::numbers::pi / 180.0;
  model_.sensing_time = s.uav.sensing_time;
}

planner::Trajectory FleetSeparation::predicted(const UavRecord& r, double now_s) const {
  const Eigen::Vector3d p = r.state.T_W_B.translation;
  // A lost UAV flies no plan (it may have crashed, or hover where it lost the link): it is
  // where it was last seen.
  if (r.lost) return planner::Trajectory::hover(p, now_s);
  if (!config_.free_running) {
    const auto it = sent_.find(r.id);
    if (it != sent_.end()) return it->second;
    return planner::Trajectory::hover(p, now_s);
  }
  // Free-running: from where it reported itself, the rest of the newest plan.
  if (r.plan.empty()) return planner::Trajectory::hover(p, now_s);
  std::size_t next = 0;
  if (r.state.plan_id == r.plan_id) {
    next = std::min<std::size_t>(r.state.waypoint_index, r.plan.size());
  }
  const auto rest = toPlanned(std::span(r.plan).subspan(next));
  return planner::Trajectory::fromPlan(p, yawOf(r.state.T_W_B.rotation), now_s, rest, model_);
}

bool FleetSeparation::deconflict(uint32_t id, const UavRegistry& registry, double now_s,
                                 std::vector<planner::PlannedWaypoint>* waypoints,
                                 bool* shortened) {
  if (shortened != nullptr) *shortened = false;
  if (!config_.enabled) return true;
  const UavRecord* self = registry.find(id);
  if (self == nullptr) return false;
  // Lost UAVs stay where they were last seen: a vehicle that stopped talking may still be
  // there.
  std::vector<planner::Trajectory> others;
  for (const auto& [other_id, _] : registry.distancesFlown()) {
    if (other_id == id) continue;
    const UavRecord* o = registry.find(other_id);
    if (o == nullptr || !o->state_received) continue;
    others.push_back(predicted(*o, now_s));
  }
  const std::size_t before = waypoints->size();
  const planner::SeparationResult r =
      planner::separate(self->state.T_W_B.translation, yawOf(self->state.T_W_B.rotation), now_s,
                        waypoints, others, model_, config_.separation);
  ++plans_checked_;
  if (!r.ok) {
    ++plans_refused_;
    spdlog::warn(
        "uav {}: new plan ({} waypoints) kept no {:.2f} m from the other UAVs after {} "
        "conflicts; keeping its previous plan",
        id, before, config_.separation.min_separation, r.conflicts);
    return false;
  }
  if (r.waited_s > 0.0) ++plans_waiting_;
  if (r.dropped_waypoints > 0) ++plans_shortened_;
  if (shortened != nullptr) *shortened = r.dropped_waypoints > 0;
  waited_s_ += r.waited_s;
  if (!others.empty())
    min_planned_separation_m_ = std::min(min_planned_separation_m_, r.min_separation_m);
  if (r.conflicts > 0) {
    spdlog::info("uav {}: separation: waits {:.0f} s, {} of {} waypoints dropped, {:.2f} m apart",
                 id, r.waited_s, r.dropped_waypoints, before, r.min_separation_m);
  }
  return true;
}

std::vector<planner::KeepOut> FleetSeparation::keepOuts(const UavRegistry& registry, double now_s,
                                                        std::span<const uint32_t> asking) const {
  std::vector<planner::KeepOut> out;
  if (!config_.enabled) return out;
  for (const auto& [id, _] : registry.distancesFlown()) {
    const UavRecord* r = registry.find(id);
    if (r == nullptr || !r->state_received) continue;
    // An asking UAV gets a new plan this round: where it is now is no place it stays.
    if (!r->lost && std::find(asking.begin(), asking.end(), id) != asking.end()) continue;
    out.push_back(
        {id, predicted(*r, now_s).knots().back().p_W, config_.separation.min_separation, r->lost});
  }
  return out;
}

void FleetSeparation::planSent(uint32_t id, const UavRecord& r, double now_s,
                               const std::vector<planner::PlannedWaypoint>& waypoints) {
  sent_[id] = planner::Trajectory::fromPlan(
      r.state.T_W_B.translation, yawOf(r.state.T_W_B.rotation), now_s, waypoints, model_);
}

void FleetSeparation::delayAll(double t_s, double duration_s) {
  if (!(duration_s > 0.0)) return;
  for (auto& [id, traj] : sent_) traj = traj.delayed(t_s, duration_s);
}

nlohmann::json FleetSeparation::statsJson() const {
  return {{"enabled", config_.enabled},
          {"min_separation_m", config_.separation.min_separation},
          {"plans_checked", plans_checked_},
          {"plans_with_waits", plans_waiting_},
          {"plans_shortened", plans_shortened_},
          {"plans_refused", plans_refused_},
          {"waited_s", waited_s_},
          {"min_planned_separation_m", min_planned_separation_m_ < 1e299
                                           ? nlohmann::json(min_planned_separation_m_)
                                           : nlohmann::json(nullptr)}};
}

}  // namespace gs::server
