#include "gs/server/uav_registry.h"

#include "gs/protocol/json.h"

namespace gs::server {

using protocol::makeError;
using protocol::Status;

Status UavRegistry::registerUav(const protocol::UavHello& hello) {
  if (auto e = protocol::validate(hello, limits_)) return e;
  auto it = uavs_.find(hello.uav_id);
  if (it == uavs_.end()) {
    UavRecord r;
    r.id = hello.uav_id;
    r.camera = hello.camera;
    r.state.uav_id = hello.uav_id;
    r.registrations = 1;
    uavs_.emplace(hello.uav_id, std::move(r));
    return std::nullopt;
  }
  UavRecord& r = it->second;
  if (!(r.camera == hello.camera)) {
    return makeError("camera", "UAV " + std::to_string(hello.uav_id) +
                                   " re-registered with a different camera model");
  }
  // A hello from a registered UAV means its process (re)started: it is back if it was lost,
  // and it counts its frames from scratch either way.
  r.lost = false;
  ++r.registrations;
  r.last_frame_seq_announced = 0;
  r.last_frame_seq_seen = 0;
  sequences_.reset(hello.uav_id);
  return std::nullopt;
}

Status UavRegistry::acceptFrame(const protocol::DepthFrame& frame) {
  auto* r = find(frame.uav_id);
  if (!r) return makeError("uav_id", "UAV " + std::to_string(frame.uav_id) + " never registered");
  if (r->lost) return makeError("uav_id", "UAV " + std::to_string(frame.uav_id) + " is lost");
  auto fail = [r](Status e) {
    ++r->frames_rejected;
    return e;
  };
  if (auto e = protocol::validate(frame, limits_)) return fail(e);
  if (auto e = protocol::validateFrameMatchesCamera(frame, r->camera)) return fail(e);
  if (auto e = sequences_.accept(frame.uav_id, frame.seq)) return fail(e);
  ++r->frames;
  return std::nullopt;
}

Status UavRegistry::updateState(const protocol::UavState& state) {
  auto* r = find(state.uav_id);
  if (!r) return makeError("uav_id", "UAV " + std::to_string(state.uav_id) + " never registered");
  if (auto e = protocol::validate(state, limits_)) return e;
  r->state = state;
  r->state_received = true;
  return std::nullopt;
}

void UavRegistry::markLost(uint32_t id) {
  if (auto* r = find(id)) {
    r->lost = true;
    r->state.status = protocol::UavStatus::kLost;
  }
}

void UavRegistry::readmit(uint32_t id) {
  if (auto* r = find(id)) {
    r->lost = false;
    ++r->registrations;
  }
}

UavRecord* UavRegistry::find(uint32_t id) {
  auto it = uavs_.find(id);
  return it == uavs_.end() ? nullptr : &it->second;
}

const UavRecord* UavRegistry::find(uint32_t id) const {
  auto it = uavs_.find(id);
  return it == uavs_.end() ? nullptr : &it->second;
}

std::vector<uint32_t> UavRegistry::activeIds() const {
  std::vector<uint32_t> ids;
  for (const auto& [id, r] : uavs_) {
    if (!r.lost) ids.push_back(id);
  }
  return ids;
}

std::map<uint32_t, double> UavRegistry::distancesFlown() const {
  std::map<uint32_t, double> out;
  for (const auto& [id, r] : uavs_) out[id] = r.state.distance_flown_m;
  return out;
}

nlohmann::json UavRegistry::toJson(const UavRecord& r) const {
  nlohmann::json j = protocol::toJson(r.state);
  j["id"] = r.id;
  j["lost"] = r.lost;
  j["identity"] = r.identity;
  j["status"] = r.lost ? "lost" : std::string(protocol::toString(r.state.status));
  j["registrations"] = r.registrations;
  j["frames"] = r.frames;
  j["frames_rejected"] = r.frames_rejected;
  j["plan_id"] = r.plan_id;
  j["plan_waypoints"] = r.plan.size();
  j["clusters"] = r.clusters;
  return j;
}

nlohmann::json UavRegistry::toJson() const {
  auto arr = nlohmann::json::array();
  for (const auto& [id, r] : uavs_) arr.push_back(toJson(r));
  return arr;
}

}  // namespace gs::server
