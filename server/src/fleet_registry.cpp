#include "gs/server/fleet_registry.h"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace gs::server {

protocol::Status FleetRegistry::hello(const protocol::UavHello& hello) {
  bool is_new = false;
  {
    std::lock_guard lock(mutex_);
    is_new = registry_.find(hello.uav_id) == nullptr;
    if (auto e = registry_.registerUav(hello)) {
      spdlog::warn("UAV {} refused: {}", hello.uav_id, e->message());
      announce("uav_refused", {{"uav", hello.uav_id}, {"field", e->field}, {"reason", e->reason}});
      return e;
    }
    registry_.find(hello.uav_id)->last_heard = Clock::now();
  }
  spdlog::info("UAV {} {}", hello.uav_id, is_new ? "registered" : "is back (re-registered)");
  announce("uav", {{"uav", hello.uav_id}, {"event", is_new ? "registered" : "back"}});
  cv_.notify_all();
  return std::nullopt;
}

protocol::Status FleetRegistry::acceptFrame(const protocol::DepthFrame& frame,
                                            protocol::CameraModel* camera) {
  std::lock_guard lock(mutex_);
  if (auto* r = registry_.find(frame.uav_id)) {
    r->last_frame_seq_seen = std::max(r->last_frame_seq_seen, frame.seq);
  }
  if (auto e = registry_.acceptFrame(frame)) {
    spdlog::warn("frame from UAV {} refused: {}", frame.uav_id, e->message());
    cv_.notify_all();  // a refused frame can still complete a step
    return e;
  }
  auto* r = registry_.find(frame.uav_id);
  r->last_heard = Clock::now();
  *camera = r->camera;
  return std::nullopt;
}

protocol::Status FleetRegistry::state(const protocol::UavState& state) {
  std::lock_guard lock(mutex_);
  auto* r = registry_.find(state.uav_id);
  if (!r)
    return protocol::makeError("uav_id",
                               "UAV " + std::to_string(state.uav_id) + " never registered");
  if (r->lost)
    return protocol::makeError("uav_id", "UAV " + std::to_string(state.uav_id) + " is lost");
  if (auto e = registry_.updateState(state)) {
    spdlog::warn("state from UAV {} refused: {}", state.uav_id, e->message());
    return e;
  }
  r->last_heard = Clock::now();
  return std::nullopt;
}

protocol::Status FleetRegistry::stepDone(const protocol::StepDone& done) {
  std::lock_guard lock(mutex_);
  auto* r = registry_.find(done.uav_id);
  if (!r)
    return protocol::makeError("uav_id",
                               "UAV " + std::to_string(done.uav_id) + " never registered");
  if (r->lost)
    return protocol::makeError("uav_id", "UAV " + std::to_string(done.uav_id) + " is lost");
  if (auto e = protocol::validate(done)) {
    spdlog::warn("step ack from UAV {} refused: {}", done.uav_id, e->message());
    return e;
  }
  if (auto e = registry_.updateState(done.state)) {
    spdlog::warn("state in step ack from UAV {} refused: {}", done.uav_id, e->message());
    return e;
  }
  r->last_step_done = std::max(r->last_step_done, done.step_id);
  r->last_frame_seq_announced = std::max(r->last_frame_seq_announced, done.last_frame_seq);
  r->last_heard = Clock::now();
  cv_.notify_all();
  return std::nullopt;
}

void FleetRegistry::markLost(uint32_t id, const std::string& why) {
  {
    std::lock_guard lock(mutex_);
    const auto* r = registry_.find(id);
    if (!r || r->lost) return;
    markLostLocked(id, why);
  }
  cv_.notify_all();
}

void FleetRegistry::markLostLocked(uint32_t id, const std::string& why) {
  auto* r = registry_.find(id);
  registry_.markLost(id);
  spdlog::warn("UAV {} lost ({}); its clusters return to the pool", id, why);
  announce("uav", {{"uav", id}, {"event", "lost"}, {"reason", why}, {"clusters", r->clusters}});
  r->clusters.clear();
  r->scheduled_ises.clear();
}

void FleetRegistry::markDone(uint32_t id) {
  std::lock_guard lock(mutex_);
  auto* r = registry_.find(id);
  if (r && !r->lost) r->state.status = protocol::UavStatus::kDone;
}

bool FleetRegistry::stepComplete(uint64_t step, Clock::duration lost_after,
                                 const std::string& lost_reason) {
  std::lock_guard lock(mutex_);
  bool all = true;
  const auto now = Clock::now();
  for (uint32_t id : registry_.activeIds()) {
    const auto* r = registry_.find(id);
    if (r->last_step_done >= step && r->last_frame_seq_seen >= r->last_frame_seq_announced) {
      continue;
    }
    all = false;
    if (now - r->last_heard > lost_after) markLostLocked(id, lost_reason);
  }
  return all;
}

}  // namespace gs::server
