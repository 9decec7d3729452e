#pragma once
// FleetRegistry: which UAV is who, what each last reported, the plan each was sent, and loss
// (DESIGN.md "Inside the station"). The thread-safe owner of a UavRegistry: transport threads
// write inputs through it, the clock waits on it, planning and views read it under its lock.
//
// Every input is validated (protocol/validation.h, the registered camera, sequence windows)
// before it changes anything; a refusal is returned naming the field, and announced on the
// event bus so the dashboard shows who was refused and why.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "gs/protocol/messages.h"
#include "gs/protocol/result.h"
#include "gs/server/event_bus.h"
#include "gs/server/uav_registry.h"

namespace gs::server {

class FleetRegistry {
 public:
  using Clock = std::chrono::steady_clock;

  explicit FleetRegistry(EventBus* events) : events_(events) {}

  // ---- inputs (any thread) ----
  // Registers a UAV, or brings a lost one back (a hello means its process (re)started).
  protocol::Status hello(const protocol::UavHello& hello);
  // Checks a frame against its UAV's camera and sequence window; on success `camera` is the
  // UAV's registered camera. Rejected frames still advance the step-sync sequence.
  protocol::Status acceptFrame(const protocol::DepthFrame& frame, protocol::CameraModel* camera);
  protocol::Status state(const protocol::UavState& state);
  protocol::Status stepDone(const protocol::StepDone& done);
  // Marks a UAV lost and returns its clusters to the pool (announced with the clusters).
  void markLost(uint32_t id, const std::string& why);
  // After the mission ended a UAV leaving is how it finishes, not a loss.
  void markDone(uint32_t id);

  // Lockstep: true once every active UAV acknowledged `step` and every frame it announced has
  // arrived. UAVs silent for longer than `lost_after` are marked lost on the way.
  bool stepComplete(uint64_t step, Clock::duration lost_after, const std::string& lost_reason);

  // f(const UavRegistry&) / f(UavRegistry&) under the registry's lock.
  template <class F>
  decltype(auto) read(F&& f) const {
    std::lock_guard lock(mutex_);
    return f(static_cast<const UavRegistry&>(registry_));
  }
  template <class F>
  decltype(auto) write(F&& f) {
    std::lock_guard lock(mutex_);
    return f(registry_);
  }
  // Waits until pred(registry) holds, something in the fleet changes or notify() is called,
  // at most until `deadline`; returns pred's value.
  template <class Pred>
  bool waitUntil(Pred&& pred, Clock::time_point deadline) {
    std::unique_lock lock(mutex_);
    if (pred(static_cast<const UavRegistry&>(registry_))) return true;
    cv_.wait_until(lock, deadline);
    return pred(static_cast<const UavRegistry&>(registry_));
  }
  void notify() { cv_.notify_all(); }

 private:
  void markLostLocked(uint32_t id, const std::string& why);
  void announce(const char* type, const nlohmann::json& data) {
    if (events_) events_->publish(type, data);
  }

  EventBus* events_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  UavRegistry registry_;
};

}  // namespace gs::server
