// Mission: what it tells the outside — plans to the fleet, JSON for REST, Prometheus text,
// map exports — and the REST way in for frames.
#include <spdlog/spdlog.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <sstream>

#include "gs/mapping/serialization.h"
#include "gs/planner/mission_planner.h"
#include "gs/protocol/json.h"
#include "gs/server/mission.h"

namespace gs::server {
namespace {

using nlohmann::json;

json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json stats(std::vector<double> v) {
  if (v.empty()) return {{"mean", 0.0}, {"p95", 0.0}, {"max", 0.0}, {"count", 0}};
  std::sort(v.begin(), v.end());
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  const size_t i95 = std::min(v.size() - 1, static_cast<size_t>(0.95 * (v.size() - 1) + 0.5));
  return {{"mean", mean}, {"p95", v[i95]}, {"max", v.back()}, {"count", v.size()}};
}

}  // namespace

void Mission::publishPlans(const planner::FleetPlan& plan) {
  json plan_summary = json::array();
  std::vector<protocol::PathAssignment> out;
  {
    std::lock_guard lock(mutex_);
    for (const auto& path : plan.paths) {
      auto* r = registry_.find(path.id);
      if (!r || r->lost) continue;
      // Kept apart in time from the plans already sent; a plan that cannot be is not sent.
      std::vector<planner::PlannedWaypoint> waypoints = path.waypoints;
      bool shortened = false;
      if (!separation_->deconflict(path.id, registry_, sim_time_s_, &waypoints, &shortened)) {
        // Kept its previous plan. If that plan is finished, this round counted its visits:
        // they must not be counted again at the next round (max_visits_per_ise).
        const bool finished = r->state_received && r->state.status == protocol::UavStatus::kIdle &&
                              r->state.plan_id == r->plan_id;
        if (finished) r->scheduled_ises.clear();
        continue;
      }
      separation_->planSent(path.id, *r, sim_time_s_, waypoints);
      protocol::PathAssignment pa;
      pa.uav_id = path.id;
      pa.plan_id = next_plan_id_++;
      for (const auto& w : waypoints) {
        pa.waypoints.push_back({w.position_W, w.yaw, w.capture, w.hold_s});
      }
      r->plan_id = pa.plan_id;
      r->plan = pa.waypoints;
      r->clusters = path.clusters;
      // A shortened plan does not fly to every viewpoint its ISEs were scheduled for; they must
      // not count as visited when it ends (max_visits_per_ise), so it schedules none.
      r->scheduled_ises = shortened ? std::vector<Eigen::Vector3i>{} : path.scheduled_ises;
      r->frames_at_plan = stats_.frames_integrated;
      plan_summary.push_back({{"uav", path.id},
                              {"plan_id", pa.plan_id},
                              {"clusters", path.clusters},
                              {"waypoints", pa.waypoints.size()},
                              {"length_m", path.length_m},
                              {"utility", path.utility}});
      out.push_back(std::move(pa));
    }
    // The inspectable round: viewpoints with their cluster, clusters with gain and UAV.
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
    last_round_json_ = {
        {"t", sim_time_s_},     {"ises", plan.ises}, {"ises_unreachable", plan.ises_unreachable},
        {"viewpoints", vps},    {"clusters", cls},   {"ms", plan.ms_total},
        {"ms_by_stage", stages}};
  }
  for (const auto& pa : out) {
    if (link_) {
      if (auto e = link_->sendPlan(pa)) {
        spdlog::error("plan for UAV {}: {}", pa.uav_id, e->message());
      }
    }
  }
  if (events_) {
    events_->publish("plan", {{"t", sim_time_s_}, {"uavs", plan_summary}, {"ms", plan.ms_total}});
  }
}

void Mission::publishMissionState() {
  protocol::MissionState ms;
  {
    std::lock_guard lock(mutex_);
    ms.phase = phase_;
    ms.sim_time_ns = protocol::secondsToNs(sim_time_s_);
    ms.frames_integrated = stats_.frames_integrated;
  }
  {
    std::shared_lock map_lock(map_mutex_);
    ms.ises_left = static_cast<uint32_t>(mapper_->ises().size());
  }
  {
    std::lock_guard lock(mutex_);
    double flown = 0.0;
    for (const auto& [id, d] : registry_.distancesFlown()) flown += d;
    timeline_.push_back({sim_time_s_, ms.ises_left, ises_unreachable_, stats_.frames_integrated,
                         stats_.replans, flown});
  }
  if (link_) link_->sendMissionState(ms);
  if (events_) {
    events_->publish("status", status());
    events_->publish("uavs", uavs());
  }
}

json Mission::status() const {
  size_t ises = 0, blocks = 0, queued = 0;
  {
    std::shared_lock map_lock(map_mutex_);
    ises = mapper_->ises().size();
    blocks = mapper_->layer().numBlocks();
  }
  {
    std::lock_guard lock(queue_mutex_);
    queued = queue_.size();
  }
  std::lock_guard lock(mutex_);
  return {
      {"state", protocol::toString(phase_)},
      {"reason", end_reason_},
      {"sim_time_s", sim_time_s_},
      {"step", step_},
      {"uavs_expected", config_.expected_uavs},
      {"uavs_registered", registry_.registeredCount()},
      {"uavs_active", registry_.activeCount()},
      {"frames_received", stats_.frames_received},
      {"frames_integrated", stats_.frames_integrated},
      {"frames_queued", queued},
      {"frames_dropped", stats_.frames_dropped},
      {"frames_rejected", stats_.frames_rejected},
      {"ises", ises},
      {"ises_reachable", ises_reachable_},
      {"ises_unreachable", ises_unreachable_},
      {"blocks", blocks},
      {"replans", stats_.replans},
      {"planner", config_.planner},
      {"scenario", config_.scenario.name},
      {"bounds",
       {{"min", vec3(config_.scenario.bounds.min)}, {"max", vec3(config_.scenario.bounds.max)}}}};
}

json Mission::uavs() const {
  std::lock_guard lock(mutex_);
  return registry_.toJson();
}

std::optional<json> Mission::uav(int id) const {
  std::lock_guard lock(mutex_);
  if (id < 0) return std::nullopt;
  const auto* r = registry_.find(static_cast<uint32_t>(id));
  if (!r) return std::nullopt;
  auto j = registry_.toJson(*r);
  json wps = json::array();
  for (const auto& w : r->plan) wps.push_back(protocol::toJson(w));
  j["plan"] = wps;
  return j;
}

json Mission::ises() const {
  std::shared_lock map_lock(map_mutex_);
  const auto& layer = mapper_->layer();
  json arr = json::array();
  for (const auto& v : mapper_->ises().ises()) arr.push_back(vec3(layer.voxelCenter(v)));
  return {{"voxel", layer.voxelSize()}, {"count", arr.size()}, {"centres", arr}};
}

json Mission::viewpoints() const {
  std::lock_guard lock(mutex_);
  return last_round_json_;
}

json Mission::clusters() const {
  std::lock_guard lock(mutex_);
  return {{"t", last_round_json_.value("t", 0.0)},
          {"clusters", last_round_json_.value("clusters", json::array())}};
}

json Mission::plan() const {
  std::lock_guard lock(mutex_);
  json out = json::object();
  for (uint32_t id : registry_.activeIds()) {
    const auto* r = registry_.find(id);
    json wps = json::array();
    for (const auto& w : r->plan) wps.push_back(protocol::toJson(w));
    out[std::to_string(id)] = {
        {"plan_id", r->plan_id}, {"clusters", r->clusters}, {"waypoints", wps}};
  }
  return out;
}

json Mission::metricsLocked() const {
  double total = 0.0;
  json per = json::object();
  for (const auto& [id, d] : registry_.distancesFlown()) {
    per[std::to_string(id)] = d;
    total += d;
  }
  return {{"completion_time_s", completion_time_s_ >= 0 ? completion_time_s_ : sim_time_s_},
          {"completed", phase_ == protocol::MissionPhase::kComplete},
          {"state", protocol::toString(phase_)},
          {"end_reason", end_reason_},
          {"path_length_m", total},
          {"path_length_per_uav_m", per},
          {"frames", stats_.frames_integrated},
          {"frames_dropped", stats_.frames_dropped},
          {"frames_rejected", stats_.frames_rejected},
          {"replans", stats_.replans},
          {"planning_ms", stats(stats_.planning_ms)},
          {"integration_ms", stats(stats_.integration_ms)},
          {"wall_time_s",
           std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count()},
          {"ises_remaining", ises_reachable_},
          {"ises_unreachable", ises_unreachable_},
          {"uavs", registry_.registeredCount()},
          {"planner", config_.planner},
          {"seed", config_.seed},
          {"separation", separation_->statsJson()}};
}

json Mission::metrics() const {
  std::lock_guard lock(mutex_);
  return metricsLocked();
}

std::string Mission::prometheusMetrics() const {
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
  gauge("gs_ises", "Incomplete surface elements in the map", s["ises"].get<double>());
  gauge("gs_ises_unreachable", "ISEs without a valid viewpoint",
        s["ises_unreachable"].get<double>());
  gauge("gs_uavs_active", "UAVs registered and not lost", s["uavs_active"].get<double>());
  gauge("gs_replans_total", "Planning rounds", s["replans"].get<double>(), "counter");
  gauge("gs_map_blocks", "Allocated TSDF blocks", s["blocks"].get<double>());
  return o.str();
}

std::string Mission::meshPly() const {
  mapping::Mesh mesh;
  {
    std::shared_lock map_lock(map_mutex_);
    mesh = mapper_->mesh().extract();
  }
  // An empty map is a valid, empty PLY: clients need no special case before the first frame.
  std::ostringstream out;
  if (!mapping::writePly(mesh, out).ok()) return {};
  return out.str();
}

std::string Mission::octomapBt() const {
  std::shared_lock map_lock(map_mutex_);
  std::ostringstream out;
  if (!mapping::exportOctomap(mapper_->layer(), out).ok()) return {};
  return out.str();
}

std::string Mission::mapSnapshot() const {
  std::shared_lock map_lock(map_mutex_);
  std::ostringstream out;
  if (!mapping::saveLayer(mapper_->layer(), out).ok()) return {};
  return out.str();
}

std::optional<ApiError> Mission::submitFrame(const FrameUpload& up, json* summary) {
  protocol::CameraModel camera;
  {
    std::lock_guard lock(mutex_);
    const auto* r = registry_.find(static_cast<uint32_t>(up.uav_id));
    if (!r) return ApiError{404, "id", "no UAV " + std::to_string(up.uav_id)};
    if (r->lost) return ApiError{409, "id", "UAV " + std::to_string(up.uav_id) + " is lost"};
    camera = r->camera;
  }
  const json meta = json::parse(up.meta_json, nullptr, false);
  if (meta.is_discarded() || !meta.is_object()) {
    return ApiError{400, "meta", "not a JSON object"};
  }
  protocol::DepthFrame frame;
  frame.uav_id = static_cast<uint32_t>(up.uav_id);
  if (!meta.contains("seq") || !meta["seq"].is_number_unsigned()) {
    return ApiError{400, "meta.seq", "missing or not a non-negative integer"};
  }
  frame.seq = meta["seq"].get<uint64_t>();
  if (meta.contains("stamp_ns")) {
    if (!meta["stamp_ns"].is_number_integer())
      return ApiError{400, "meta.stamp_ns", "not an integer"};
    frame.stamp_ns = meta["stamp_ns"].get<int64_t>();
  }
  if (!meta.contains("T_W_B")) return ApiError{400, "meta.T_W_B", "missing pose"};
  auto pose = protocol::fromJson<protocol::Pose>(meta["T_W_B"]);
  if (!pose.ok()) return ApiError{400, "meta.T_W_B." + pose.error().field, pose.error().reason};
  frame.T_W_B = *pose;

  frame.image.width = camera.width;
  frame.image.height = camera.height;
  if (up.depth_is_png) {
    std::vector<uint8_t> bytes(up.depth_bytes.begin(), up.depth_bytes.end());
    cv::Mat img;
    try {
      img = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
      img = cv::Mat();
    }
    if (img.empty()) return ApiError{400, "depth", "not a decodable PNG image"};
    if (img.type() != CV_16UC1) return ApiError{400, "depth", "PNG must be 16-bit single channel"};
    if (static_cast<uint32_t>(img.cols) != camera.width ||
        static_cast<uint32_t>(img.rows) != camera.height) {
      return ApiError{400, "depth",
                      "image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                          ", camera is " + std::to_string(camera.width) + "x" +
                          std::to_string(camera.height)};
    }
    frame.image.depth_mm.resize(size_t{camera.width} * camera.height);
    for (int v = 0; v < img.rows; ++v) {
      std::memcpy(&frame.image.depth_mm[size_t(v) * camera.width], img.ptr<uint16_t>(v),
                  camera.width * sizeof(uint16_t));
    }
  } else {
    const size_t expected = size_t{camera.width} * camera.height * sizeof(uint16_t);
    if (up.depth_bytes.size() != expected) {
      return ApiError{400, "depth",
                      "raw depth must be width*height*2 = " + std::to_string(expected) + " bytes"};
    }
    frame.image.depth_mm.resize(size_t{camera.width} * camera.height);
    std::memcpy(frame.image.depth_mm.data(), up.depth_bytes.data(), expected);
  }
  // Validated here too so the client gets the reason; onFrame re-checks under its lock.
  if (auto e = protocol::validate(frame)) return ApiError{400, e->field, e->reason};
  const uint64_t seq = frame.seq;
  if (auto e = onFrame(std::move(frame))) {
    return ApiError{e->field == "queue" ? 503 : 400, e->field, e->reason};
  }
  *summary = {{"uav", up.uav_id}, {"seq", seq}, {"queued", true}};
  return std::nullopt;
}

}  // namespace gs::server
