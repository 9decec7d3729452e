#include "gs/server/mission_view.h"

#include <algorithm>
#include <numeric>
#include <sstream>

#include "gs/mapping/serialization.h"
#include "gs/protocol/json.h"

namespace gs::server {
namespace {

using nlohmann::json;

json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json summary(std::vector<double> v) {
  if (v.empty()) return {{"mean", 0.0}, {"p95", 0.0}, {"max", 0.0}, {"count", 0}};
  std::sort(v.begin(), v.end());
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  const size_t i95 = std::min(v.size() - 1, static_cast<size_t>(0.95 * (v.size() - 1) + 0.5));
  return {{"mean", mean}, {"p95", v[i95]}, {"max", v.back()}, {"count", v.size()}};
}

json clockWallJson(const ClockWallTime& w) {
  return {
      {"send", w.send}, {"wait_fleet", w.wait_fleet}, {"settle", w.settle}, {"record", w.record},
      {"plan", w.plan}, {"after", w.after},           {"ticks", w.ticks}};
}

}  // namespace

MissionView::MissionView(const MissionConfig& config, const MissionClock* clock,
                         const FleetRegistry* fleet, const MapPipeline* map,
                         const PlanningStep* planning)
    : config_(config), clock_(clock), fleet_(fleet), map_(map), planning_(planning) {}

void MissionView::recordPoses(double sim_time_s) {
  std::vector<PathSample> now;
  fleet_->read([&](const UavRegistry& registry) {
    for (uint32_t id : registry.activeIds()) {
      const UavRecord* r = registry.find(id);
      if (!r->state_received) continue;  // no pose yet: not at the origin
      const auto& p = r->state.T_W_B.translation;
      now.push_back({id, sim_time_s, p.x(), p.y(), p.z(), yawOf(r->state.T_W_B.rotation)});
    }
  });
  std::lock_guard lock(history_mutex_);
  samples_.insert(samples_.end(), now.begin(), now.end());
}

TimelineSample MissionView::recordTimeline(double sim_time_s) {
  TimelineSample row;
  row.t = sim_time_s;
  row.ises = map_->read([](const mapping::Mapper& m) { return m.ises().size(); });
  const auto plans = planning_->stats();
  row.ises_unreachable = plans.ises_unreachable;
  row.replans = plans.replans;
  row.frames = map_->counts().integrated;
  row.path_length_m = fleet_->read([](const UavRegistry& r) {
    double flown = 0.0;
    for (const auto& [id, d] : r.distancesFlown()) flown += d;
    return flown;
  });
  std::lock_guard lock(history_mutex_);
  timeline_.push_back(row);
  return row;
}

json MissionView::status() const {
  size_t ises = 0, blocks = 0;
  map_->read([&](const mapping::Mapper& m) {
    ises = m.ises().size();
    blocks = m.layer().numBlocks();
  });
  const auto frames = map_->counts();
  const auto plans = planning_->stats();
  size_t registered = 0, active = 0;
  fleet_->read([&](const UavRegistry& r) {
    registered = r.registeredCount();
    active = r.activeCount();
  });
  const auto refused = fleet_->refusals();
  return {
      {"state", protocol::toString(clock_->phase())},
      {"reason", clock_->endReason()},
      {"sim_time_s", clock_->simTime()},
      {"step", clock_->step()},
      {"uavs_expected", config_.expected_uavs},
      {"uavs_registered", registered},
      {"uavs_active", active},
      {"frames_received", frames.received},
      {"frames_integrated", frames.integrated},
      {"frames_queued", map_->queued()},
      {"frames_dropped", frames.dropped},
      {"frames_rejected", frames.rejected},
      {"hellos_refused", refused.hellos},
      {"inputs_refused_identity", refused.identity},
      {"fleet_authenticated", !config_.fleet_identities.empty()},
      {"ises", ises},
      {"ises_reachable", plans.ises_reachable},
      {"ises_unreachable", plans.ises_unreachable},
      {"blocks", blocks},
      {"replans", plans.replans},
      {"planner", config_.planner},
      {"scenario", config_.scenario.name},
      {"bounds",
       {{"min", vec3(config_.scenario.bounds.min)}, {"max", vec3(config_.scenario.bounds.max)}}}};
}

json MissionView::uavs() const {
  return fleet_->read([](const UavRegistry& r) { return r.toJson(); });
}

std::optional<json> MissionView::uav(int id) const {
  if (id < 0) return std::nullopt;
  return fleet_->read([&](const UavRegistry& registry) -> std::optional<json> {
    const auto* r = registry.find(static_cast<uint32_t>(id));
    if (!r) return std::nullopt;
    auto j = registry.toJson(*r);
    json wps = json::array();
    for (const auto& w : r->plan) wps.push_back(protocol::toJson(w));
    j["plan"] = wps;
    return j;
  });
}

json MissionView::ises() const {
  return map_->read([](const mapping::Mapper& m) {
    const auto& layer = m.layer();
    json arr = json::array();
    for (const auto& v : m.ises().ises()) arr.push_back(vec3(layer.voxelCenter(v)));
    return json{{"voxel", layer.voxelSize()}, {"count", arr.size()}, {"centres", arr}};
  });
}

json MissionView::viewpoints() const { return planning_->lastRound(); }

json MissionView::clusters() const {
  const json round = planning_->lastRound();
  return {{"t", round.value("t", 0.0)}, {"clusters", round.value("clusters", json::array())}};
}

json MissionView::plan() const {
  return fleet_->read([](const UavRegistry& registry) {
    json out = json::object();
    for (uint32_t id : registry.activeIds()) {
      const auto* r = registry.find(id);
      json wps = json::array();
      for (const auto& w : r->plan) wps.push_back(protocol::toJson(w));
      out[std::to_string(id)] = {
          {"plan_id", r->plan_id}, {"clusters", r->clusters}, {"waypoints", wps}};
    }
    return out;
  });
}

json MissionView::metrics() const {
  double total = 0.0;
  json per = json::object();
  size_t registered = 0;
  fleet_->read([&](const UavRegistry& r) {
    for (const auto& [id, d] : r.distancesFlown()) {
      per[std::to_string(id)] = d;
      total += d;
    }
    registered = r.registeredCount();
  });
  const auto frames = map_->counts();
  const auto plans = planning_->stats();
  const auto refused = fleet_->refusals();
  const auto phase = clock_->phase();
  // Per UAV: frames in the map, the newest of them, and how far the UAV was told its frames
  // are safe (journaled): a crash may lose nothing up to "acked".
  json per_uav_frames = json::object();
  {
    const MapCheckpointInfo covered = map_->covered();
    for (const auto& [id, n] : covered.frames_per_uav) {
      per_uav_frames[std::to_string(id)]["integrated"] = n;
    }
    for (const auto& [id, seq] : covered.last_seq) {
      per_uav_frames[std::to_string(id)]["last_seq"] = seq;
    }
    for (const auto& [id, seq] : map_->ackedFrames()) {
      per_uav_frames[std::to_string(id)]["acked"] = seq;
    }
  }
  return {{"completion_time_s", clock_->completionTime()},
          {"completed", phase == protocol::MissionPhase::kComplete},
          {"state", protocol::toString(phase)},
          {"end_reason", clock_->endReason()},
          {"path_length_m", total},
          {"path_length_per_uav_m", per},
          {"frames", frames.integrated},
          {"frames_per_uav", per_uav_frames},
          {"frames_dropped", frames.dropped},
          {"frames_rejected", frames.rejected},
          {"hellos_refused", refused.hellos},
          {"inputs_refused_identity", refused.identity},
          // DDS Security: only certified UAVs joined, each as its own id, payloads encrypted.
          {"fleet_authenticated", !config_.fleet_identities.empty()},
          {"replans", plans.replans},
          {"exploration_plans", plans.exploration_plans},
          {"planning_errors", plans.planning_errors},
          {"planning_ms", summary(plans.planning_ms)},
          {"planning_stage_ms_total", plans.stage_ms_total},
          {"integration_ms", summary(map_->integrationMs())},
          {"wall_time_s",
           std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count()},
          {"clock_wall_s", clockWallJson(clock_->wallTime())},
          {"ises_remaining", plans.ises_reachable},
          {"ises_unreachable", plans.ises_unreachable},
          {"ises_unreachable_by_why",
           {{"no_pose", plans.ises_no_pose},
            {"no_path", plans.ises_no_path},
            {"given_up", plans.ises_given_up}}},
          {"uavs", registered},
          {"planner", config_.planner},
          {"seed", config_.seed},
          {"separation", planning_->separationJson()}};
}

std::string MissionView::prometheusMetrics() const {
  const json s = status();
  std::ostringstream o;
  auto gauge = [&o](const char* name, const char* help, double v, const char* type = "gauge") {
    o << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n'
      << name << ' ' << v << '\n';
  };
  gauge("gs_sim_time_seconds", "Mission sim time", s["sim_time_s"].get<double>());
  gauge("gs_frames_integrated_total", "Depth frames integrated",
        s["frames_integrated"].get<double>(), "counter");
  gauge("gs_frames_dropped_total", "Frames dropped because integration fell behind",
        s["frames_dropped"].get<double>(), "counter");
  gauge("gs_frames_rejected_total", "Frames refused by validation",
        s["frames_rejected"].get<double>(), "counter");
  gauge("gs_frames_queued", "Frames waiting for integration", s["frames_queued"].get<double>());
  gauge("gs_hellos_refused_total",
        "Hellos refused: bad, outside the fleet, or for an id a live participant holds",
        s["hellos_refused"].get<double>(), "counter");
  gauge("gs_inputs_refused_identity_total",
        "Frames, states and acks for a UAV from another participant than its holder",
        s["inputs_refused_identity"].get<double>(), "counter");
  gauge("gs_ises", "Incomplete surface elements in the map", s["ises"].get<double>());
  gauge("gs_ises_unreachable", "ISEs without a valid viewpoint",
        s["ises_unreachable"].get<double>());
  gauge("gs_uavs_active", "UAVs registered and not lost", s["uavs_active"].get<double>());
  gauge("gs_replans_total", "Planning rounds", s["replans"].get<double>(), "counter");
  gauge("gs_map_blocks", "Allocated TSDF blocks", s["blocks"].get<double>());
  return o.str();
}

std::string MissionView::meshPly() const {
  const mapping::Mesh mesh =
      map_->read([](const mapping::Mapper& m) { return m.mesh().extract(); });
  // An empty map is a valid, empty PLY: clients need no special case before the first frame.
  std::ostringstream out;
  if (!mapping::writePly(mesh, out).ok()) return {};
  return out.str();
}

mapping::Mesh MissionView::mesh() const {
  return map_->read([](const mapping::Mapper& m) { return m.mesh().extract(); });
}

std::vector<MissionView::UavPose> MissionView::uavPoses() const {
  return fleet_->read([](const UavRegistry& registry) {
    std::vector<UavPose> out;
    for (uint32_t id : registry.activeIds()) {
      const auto* r = registry.find(id);
      if (r && r->state_received) out.push_back({id, r->state.T_W_B, r->state.stamp_ns});
    }
    return out;
  });
}

double MissionView::voxelSize() const {
  return map_->read([](const mapping::Mapper& m) { return m.layer().voxelSize(); });
}

std::string MissionView::octomapBt() const {
  std::ostringstream out;
  const bool ok = map_->read(
      [&](const mapping::Mapper& m) { return mapping::exportOctomap(m.layer(), out).ok(); });
  return ok ? out.str() : std::string{};
}

std::string MissionView::mapSnapshot() const {
  std::ostringstream out;
  const bool ok =
      map_->read([&](const mapping::Mapper& m) { return mapping::saveLayer(m.layer(), out).ok(); });
  return ok ? out.str() : std::string{};
}

}  // namespace gs::server
