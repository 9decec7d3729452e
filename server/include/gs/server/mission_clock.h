#pragma once
// MissionClock: the mission's phases, its sim time and its outcome (DESIGN.md "Inside the
// station"). It waits for the fleet, then ticks:
//   lockstep      send ClockTick(step) ─▶ wait until every active UAV acknowledged it (UAVs
//                 silent for lost_timeout_s are lost) ─▶ settle ─▶ plan ─▶ next tick; sim time
//                 advances by step_s (plus the planning time when it is charged to the fleet).
//   free-running  sim time = wall time × time_scale; the fleet is not waited for, so planning
//                 time is spent by UAVs flying on, as in a real flight.
// What a tick does (integration, planning, recording) is the mission's: MissionSteps.
//
// waiting → running → complete | aborted, with a reason for every end. Thread-safe.

#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "gs/protocol/messages.h"
#include "gs/server/event_bus.h"
#include "gs/server/fleet_link.h"
#include "gs/server/fleet_registry.h"
#include "gs/server/mission_config.h"
#include "gs/server/mission_service.h"

namespace gs::server {

struct MissionClockConfig {
  ClockMode mode = ClockMode::kLockstep;
  double step_s = 0.2;                // sim seconds per tick
  double time_scale = 10.0;           // free-running: sim seconds per wall second
  bool charge_planning_time = false;  // lockstep: UAVs hover while the station plans
  double lost_timeout_s = 10.0;       // lockstep: wall seconds a UAV may hold up a step
  double start_timeout_s = 120.0;     // wall seconds waiting for the fleet
  double rejoin_timeout_s = 30.0;     // wall seconds with no live UAV before "fleet lost"
  double sim_timeout_s = 3600.0;      // sim seconds before "sim-time limit reached"
  int expected_uavs = 1;              // the mission starts when this many registered

  static MissionClockConfig from(const MissionConfig& mission);
};

// How a mission ended, as the planning step saw it.
struct MissionEnd {
  protocol::MissionPhase phase = protocol::MissionPhase::kComplete;
  std::string reason;
};

// The mission's work inside a tick, in the order the clock calls it.
struct MissionSteps {
  std::function<void()> settle;            // lockstep: integrate the step's frames
  std::function<void(double t_s)> record;  // sample poses
  // Plan and publish; an end when the mission is over (complete, or aborted and why).
  std::function<std::optional<MissionEnd>(double t_s)> plan;
  std::function<void(double t_s, double hold_s)> charged;  // planning time charged to the fleet
  std::function<void(uint64_t step)> after;                // periodic outputs
};

// Where the clock loop's wall time went, in seconds (measured, so it differs run to run): what
// a mission's wall time costs, by the tick's parts. `wait_fleet` is the UAVs stepping (and, in
// free-running, the tick period); `after` the periodic outputs and checkpoints.
struct ClockWallTime {
  double send = 0.0, wait_fleet = 0.0, settle = 0.0, record = 0.0, plan = 0.0, after = 0.0;
  uint64_t ticks = 0;
};

class MissionClock {
 public:
  MissionClock(MissionClockConfig config, FleetRegistry* fleet, EventBus* events);

  void setFleetLink(FleetLink* link) { link_ = link; }
  // Per UAV, the newest frame the station acknowledges (journaled), sent in every tick.
  void setFrameAcks(std::function<std::map<uint32_t, uint64_t>()> acks) { acks_ = std::move(acks); }

  // Waits for the fleet (or mission/start), then ticks until the mission ends.
  protocol::MissionPhase run(const MissionSteps& steps);

  // Resume: the clock continues from a checkpoint's step and sim time (call before run()).
  void restore(uint64_t step, double sim_time_s);

  std::optional<ApiError> requestStart();
  void requestStop(const std::string& reason);

  protocol::MissionPhase phase() const;
  bool ended() const;
  std::string endReason() const;
  double simTime() const;
  uint64_t step() const;
  // Sim time at completion; while running (or after an abort) the current sim time.
  double completionTime() const;
  ClockWallTime wallTime() const;

 private:
  bool waitForFleet();
  void runLockstep(const MissionSteps& steps);
  void runFreeRunning(const MissionSteps& steps);
  void waitForStep(uint64_t step);
  // Ends the mission (aborted) on a stop request, a lost fleet or the sim-time limit. With no
  // live UAV it first waits up to rejoin_timeout_s for one to (re)join.
  bool abortIfOver();
  bool waitForRejoin();
  bool end(const std::optional<MissionEnd>& end);
  void setPhase(protocol::MissionPhase phase, const std::string& reason);
  void sendTick(protocol::ClockTick tick);
  void addWallTime(const ClockWallTime& w);

  MissionClockConfig config_;
  FleetRegistry* fleet_;
  EventBus* events_;
  FleetLink* link_ = nullptr;
  std::function<std::map<uint32_t, uint64_t>()> acks_;

  mutable std::mutex mutex_;
  protocol::MissionPhase phase_ = protocol::MissionPhase::kWaiting;
  std::string end_reason_;
  double sim_time_s_ = 0.0;
  double completion_time_s_ = -1.0;
  uint64_t step_ = 0;
  ClockWallTime wall_;
  std::atomic<bool> start_requested_{false};
  std::atomic<bool> stop_requested_{false};
};

}  // namespace gs::server
