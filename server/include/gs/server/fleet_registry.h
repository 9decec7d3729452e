#pragma once
// FleetRegistry: which UAV is who, what each last reported, the plan each was sent, and loss
// (DESIGN.md "Inside the station"). The thread-safe owner of a UavRegistry: transport threads
// write inputs through it, the clock waits on it, planning and views read it under its lock.
//
// Every input is validated (protocol/validation.h, the registered camera, sequence windows)
// before it changes anything; a refusal is returned naming the field, and announced on the
// event bus so the dashboard shows who was refused and why.
//
// Identity (issue 22): an id belongs to the mission's fleet (0 .. fleet_size − 1) and, once
// registered, to the participant that said hello (`sender`, the DDS participant GUID; empty
// for inputs that carry none, such as REST uploads behind the bearer token). A hello for an id
// outside the fleet, or from a second participant while the id is live, is refused and leaves
// the holder alone; so are frames, states and acks from anyone but the holder. A holder that
// was declared lost and speaks again is re-admitted (liveliness regained); a new participant
// takes a lost id over with a hello (a restarted process). With DDS Security the ids are bound
// to certificates beforehand (bindIdentities): a hello for id k from any participant but the
// one authenticated as uav<k> is refused, whoever held the id before.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "gs/protocol/dds.h"
#include "gs/protocol/messages.h"
#include "gs/protocol/result.h"
#include "gs/server/event_bus.h"
#include "gs/server/uav_registry.h"

namespace gs::server {

class FleetRegistry {
 public:
  using Clock = std::chrono::steady_clock;

  // fleet_size: ids 0 .. fleet_size − 1 may register; 0 = any id.
  explicit FleetRegistry(EventBus* events, uint32_t fleet_size = 0)
      : events_(events), fleet_size_(fleet_size) {}

  struct Refusals {
    uint64_t hellos = 0;    // outside the fleet, id held by another participant, bad hello
    uint64_t identity = 0;  // frames / states / acks from another participant than the holder
  };

  // ---- inputs (any thread) ----
  // Registers a UAV, or brings a lost one back (a hello from a new participant: its process
  // restarted). A repeated hello from the holder changes nothing.
  protocol::Status hello(const protocol::UavHello& hello, const std::string& sender = "");
  // Checks a frame against its UAV's holder, camera and sequence window; on success `camera` is
  // the UAV's registered camera. Refused frames from the holder still advance step sync.
  protocol::Status acceptFrame(const protocol::DepthFrame& frame, protocol::CameraModel* camera,
                               const std::string& sender = "");
  // The same checks on a frame's header alone (id held by this sender, the registered camera's
  // size), so a transport can refuse a frame before copying its image.
  protocol::Status precheckFrame(const protocol::FrameHeader& header);
  protocol::Status state(const protocol::UavState& state, const std::string& sender = "");
  protocol::Status stepDone(const protocol::StepDone& done, const std::string& sender = "");
  // Marks a UAV lost and returns its clusters to the pool (announced with the clusters).
  void markLost(uint32_t id, const std::string& why);
  // After the mission ended a UAV leaving is how it finishes, not a loss.
  void markDone(uint32_t id);

  // Lockstep: true once every active UAV acknowledged `step` and every frame it announced has
  // arrived. A UAV silent for longer than `lost_after`, counted from `since` (when the station
  // started waiting, so its own stalls and a UAV's wait before the start do not count), is
  // marked lost on the way.
  bool stepComplete(uint64_t step, Clock::duration lost_after, Clock::time_point since,
                    const std::string& lost_reason);
  // The mission starts now: every UAV's silence clock restarts, and UAVs admitted from now on
  // take their step-sync baseline from their first ack (their earlier frames went elsewhere).
  void missionStarted();
  // Resume: the same for the UAVs that register with the resumed station.
  void baselineOnAdmission() {
    std::lock_guard lock(mutex_);
    baseline_on_admission_ = true;
  }

  // DDS Security: id -> the GUID prefix its certificate gives (MissionConfig::fleet_identities).
  // Once bound, only that participant may say hello for the id.
  void bindIdentities(std::map<uint32_t, std::string> prefixes) {
    std::lock_guard lock(mutex_);
    bound_identities_ = std::move(prefixes);
  }

  Refusals refusals() const;
  size_t activeCount() const {
    std::lock_guard lock(mutex_);
    return registry_.activeCount();
  }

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
  // Refuses an input for `id` from anyone but its holder (counted, logged once per sender).
  protocol::Status checkSender(const UavRecord& r, const std::string& sender, const char* what);
  // A lost holder speaking again is back.
  void readmitIfHolder(UavRecord* r, const std::string& sender);
  void announce(const char* type, const nlohmann::json& data) {
    if (events_) events_->publish(type, data);
  }

  EventBus* events_;
  uint32_t fleet_size_;
  mutable std::mutex mutex_;
  Refusals refusals_;
  bool baseline_on_admission_ = false;
  std::map<uint32_t, std::string> bound_identities_;
  std::condition_variable cv_;
  UavRegistry registry_;
};

}  // namespace gs::server
