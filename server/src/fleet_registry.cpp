#include "gs/server/fleet_registry.h"

#include "gs/protocol/fleet_keys.h"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace gs::server {
namespace {

std::string uavName(uint32_t id) { return "UAV " + std::to_string(id); }

std::string shortId(const std::string& sender) {
  return sender.empty() ? "(none)" : sender.substr(0, 12);
}

}  // namespace

protocol::Status FleetRegistry::hello(const protocol::UavHello& hello, const std::string& sender) {
  bool is_new = false;
  {
    std::lock_guard lock(mutex_);
    auto refuse = [&](protocol::Status e) {
      ++refusals_.hellos;
      spdlog::warn("UAV {} refused: {}", hello.uav_id, e->message());
      announce("uav_refused", {{"uav", hello.uav_id}, {"field", e->field}, {"reason", e->reason}});
      return e;
    };
    if (auto e = protocol::validate(hello)) return refuse(e);
    if (fleet_size_ > 0 && hello.uav_id >= fleet_size_) {
      return refuse(protocol::makeError("uav_id", uavName(hello.uav_id) +
                                                      " is not in this mission's fleet (ids 0.." +
                                                      std::to_string(fleet_size_ - 1) + ")"));
    }
    if (!bound_identities_.empty()) {
      auto it = bound_identities_.find(hello.uav_id);
      if (it == bound_identities_.end() || sender.compare(0, 12, it->second) != 0) {
        return refuse(protocol::makeError(
            "uav_id", uavName(hello.uav_id) + "'s hello comes from participant " + shortId(sender) +
                          ", not the one authenticated as " + protocol::uavIdentity(hello.uav_id) +
                          (it == bound_identities_.end() ? " (no such certificate)"
                                                         : " (" + it->second + ")")));
      }
    }
    const UavRecord* before = registry_.find(hello.uav_id);
    is_new = before == nullptr;
    if (before && !before->lost && !before->identity.empty()) {
      if (sender == before->identity) return std::nullopt;  // the holder repeating itself
      return refuse(protocol::makeError(
          "uav_id", uavName(hello.uav_id) + " is held by a live participant (" +
                        shortId(before->identity) + "); " + shortId(sender) + " cannot claim it"));
    }
    if (auto e = registry_.registerUav(hello)) return refuse(e);
    auto* r = registry_.find(hello.uav_id);
    r->identity = sender;
    r->last_heard = Clock::now();
    // Frames this process numbered before it was admitted went elsewhere or were refused:
    // once the mission runs, its first step ack sets the step-sync baseline.
    r->sync_baseline_pending = baseline_on_admission_;
  }
  spdlog::info("UAV {} {}", hello.uav_id, is_new ? "registered" : "is back (re-registered)");
  announce("uav", {{"uav", hello.uav_id}, {"event", is_new ? "registered" : "back"}});
  cv_.notify_all();
  return std::nullopt;
}

protocol::Status FleetRegistry::checkSender(const UavRecord& r, const std::string& sender,
                                            const char* what) {
  if (sender.empty() || r.identity.empty() || sender == r.identity) return std::nullopt;
  ++refusals_.identity;
  // Counted every time, logged sparsely: an impostor writing at frame rate must not flood.
  if ((refusals_.identity & (refusals_.identity - 1)) == 0) {
    spdlog::warn("{} for UAV {} from participant {}, not its holder {} (refused, {} so far)", what,
                 r.id, shortId(sender), shortId(r.identity), refusals_.identity);
  }
  return protocol::makeError("uav_id", std::string(what) + " for " + uavName(r.id) +
                                           " from another participant than the registered one");
}

void FleetRegistry::readmitIfHolder(UavRecord* r, const std::string& sender) {
  if (!r->lost || r->identity.empty() || sender != r->identity) return;
  registry_.readmit(r->id);
  spdlog::info("UAV {} is back (liveliness regained)", r->id);
  announce("uav", {{"uav", r->id}, {"event", "back"}});
}

protocol::Status FleetRegistry::acceptFrame(const protocol::DepthFrame& frame,
                                            protocol::CameraModel* camera,
                                            const std::string& sender) {
  std::lock_guard lock(mutex_);
  if (auto* holder = registry_.find(frame.uav_id)) {
    if (auto e = checkSender(*holder, sender, "frame")) return e;
    readmitIfHolder(holder, sender);
    holder->last_frame_seq_seen = std::max(holder->last_frame_seq_seen, frame.seq);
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

protocol::Status FleetRegistry::precheckFrame(const protocol::FrameHeader& h) {
  std::lock_guard lock(mutex_);
  auto* r = registry_.find(h.uav_id);
  if (!r) return protocol::makeError("uav_id", uavName(h.uav_id) + " never registered");
  if (auto e = checkSender(*r, h.sender, "frame")) return e;
  if (h.width != r->camera.width || h.height != r->camera.height) {
    // The holder's frame, refused: it still counts for step sync.
    r->last_frame_seq_seen = std::max(r->last_frame_seq_seen, h.seq);
    ++r->frames_rejected;
    cv_.notify_all();
    return protocol::makeError("image.width", "frame is " + std::to_string(h.width) + "x" +
                                                  std::to_string(h.height) + ", " +
                                                  uavName(h.uav_id) + "'s camera is " +
                                                  std::to_string(r->camera.width) + "x" +
                                                  std::to_string(r->camera.height));
  }
  return std::nullopt;
}

protocol::Status FleetRegistry::state(const protocol::UavState& state, const std::string& sender) {
  std::lock_guard lock(mutex_);
  auto* r = registry_.find(state.uav_id);
  if (!r) return protocol::makeError("uav_id", uavName(state.uav_id) + " never registered");
  if (auto e = checkSender(*r, sender, "state")) return e;
  readmitIfHolder(r, sender);
  if (r->lost) return protocol::makeError("uav_id", uavName(state.uav_id) + " is lost");
  if (auto e = registry_.updateState(state)) {
    spdlog::warn("state from UAV {} refused: {}", state.uav_id, e->message());
    return e;
  }
  r->last_heard = Clock::now();
  cv_.notify_all();
  return std::nullopt;
}

protocol::Status FleetRegistry::stepDone(const protocol::StepDone& done,
                                         const std::string& sender) {
  std::lock_guard lock(mutex_);
  auto* r = registry_.find(done.uav_id);
  if (!r) return protocol::makeError("uav_id", uavName(done.uav_id) + " never registered");
  if (auto e = checkSender(*r, sender, "step ack")) return e;
  readmitIfHolder(r, sender);
  if (r->lost) return protocol::makeError("uav_id", uavName(done.uav_id) + " is lost");
  if (auto e = protocol::validate(done)) {
    spdlog::warn("step ack from UAV {} refused: {}", done.uav_id, e->message());
    return e;
  }
  if (auto e = registry_.updateState(done.state)) {
    spdlog::warn("state in step ack from UAV {} refused: {}", done.uav_id, e->message());
    return e;
  }
  r->last_step_done = std::max(r->last_step_done, done.step_id);
  if (r->sync_baseline_pending) {
    r->sync_baseline_pending = false;
    r->last_frame_seq_seen = std::max(r->last_frame_seq_seen, done.last_frame_seq);
  }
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

bool FleetRegistry::stepComplete(uint64_t step, Clock::duration lost_after, Clock::time_point since,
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
    if (now - std::max(r->last_heard, since) > lost_after) markLostLocked(id, lost_reason);
  }
  return all;
}

void FleetRegistry::missionStarted() {
  std::lock_guard lock(mutex_);
  baseline_on_admission_ = true;
  const auto now = Clock::now();
  for (uint32_t id : registry_.activeIds()) registry_.find(id)->last_heard = now;
}

FleetRegistry::Refusals FleetRegistry::refusals() const {
  std::lock_guard lock(mutex_);
  return refusals_;
}

}  // namespace gs::server
