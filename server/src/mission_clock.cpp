#include "gs/server/mission_clock.h"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace gs::server {
namespace {

using protocol::MissionPhase;
using Clock = std::chrono::steady_clock;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// Adds the wall time since `t0` to `sum`, restarts `t0` and returns that time [s].
double lap(Clock::time_point& t0, double& sum) {
  const auto now = Clock::now();
  const double s = std::chrono::duration<double>(now - t0).count();
  sum += s;
  t0 = now;
  return s;
}

}  // namespace

MissionClockConfig MissionClockConfig::from(const MissionConfig& m) {
  MissionClockConfig c;
  c.mode = m.clock;
  c.step_s = m.step_s;
  c.time_scale = m.time_scale;
  c.charge_planning_time = m.charge_planning_time;
  c.lost_timeout_s = m.lost_timeout_s;
  c.start_timeout_s = m.start_timeout_s;
  c.rejoin_timeout_s = m.rejoin_timeout_s;
  c.sim_timeout_s = m.scenario.timeout_s;
  c.expected_uavs = std::max(1, m.expected_uavs);
  return c;
}

MissionClock::MissionClock(MissionClockConfig config, FleetRegistry* fleet, EventBus* events)
    : config_(config), fleet_(fleet), events_(events) {}

MissionPhase MissionClock::phase() const {
  std::lock_guard lock(mutex_);
  return phase_;
}

bool MissionClock::ended() const {
  const auto p = phase();
  return p == MissionPhase::kComplete || p == MissionPhase::kAborted;
}

std::string MissionClock::endReason() const {
  std::lock_guard lock(mutex_);
  return end_reason_;
}

double MissionClock::simTime() const {
  std::lock_guard lock(mutex_);
  return sim_time_s_;
}

uint64_t MissionClock::step() const {
  std::lock_guard lock(mutex_);
  return step_;
}

double MissionClock::completionTime() const {
  std::lock_guard lock(mutex_);
  return completion_time_s_ >= 0 ? completion_time_s_ : sim_time_s_;
}

ClockWallTime MissionClock::wallTime() const {
  std::lock_guard lock(mutex_);
  return wall_;
}

void MissionClock::setPhase(MissionPhase phase, const std::string& reason) {
  double t = 0.0;
  {
    std::lock_guard lock(mutex_);
    if (phase_ == phase) return;
    phase_ = phase;
    if (!reason.empty()) end_reason_ = reason;
    if (phase == MissionPhase::kComplete) completion_time_s_ = sim_time_s_;
    t = sim_time_s_;
  }
  spdlog::info("mission {}{}", protocol::toString(phase), reason.empty() ? "" : ": " + reason);
  if (events_) {
    events_->publish("mission",
                     {{"state", protocol::toString(phase)}, {"reason", reason}, {"t", t}});
  }
}

void MissionClock::restore(uint64_t step, double sim_time_s) {
  std::lock_guard lock(mutex_);
  step_ = step;
  sim_time_s_ = sim_time_s;
}

std::optional<ApiError> MissionClock::requestStart() {
  const auto p = phase();
  if (p != MissionPhase::kWaiting) {
    return ApiError{409, "state", "mission is already " + std::string(protocol::toString(p))};
  }
  if (fleet_->activeCount() == 0) {
    return ApiError{409, "uavs", "no UAV has registered yet"};
  }
  start_requested_ = true;
  fleet_->notify();
  return std::nullopt;
}

void MissionClock::requestStop(const std::string& reason) {
  {
    std::lock_guard lock(mutex_);
    if (end_reason_.empty()) end_reason_ = reason;
  }
  stop_requested_ = true;
  fleet_->notify();
}

bool MissionClock::waitForFleet() {
  const auto deadline = Clock::now() + seconds(config_.start_timeout_s);
  const auto expected = static_cast<size_t>(config_.expected_uavs);
  for (;;) {
    const bool ready = fleet_->waitUntil(
        [&](const UavRegistry& r) {
          return stop_requested_ || start_requested_ || r.activeCount() >= expected;
        },
        deadline);
    if (stop_requested_) break;
    if (ready) {
      // Silence counts from now: a UAV that registered long before the start is not silent.
      fleet_->missionStarted();
      setPhase(MissionPhase::kRunning, "");
      return true;
    }
    if (Clock::now() >= deadline) {
      const size_t came = fleet_->activeCount();
      setPhase(MissionPhase::kAborted, "timed out waiting for " + std::to_string(expected) +
                                           " UAVs (" + std::to_string(came) + " came)");
      return false;
    }
  }
  const auto reason = endReason();
  setPhase(MissionPhase::kAborted, reason.empty() ? "stopped" : reason);
  return false;
}

MissionPhase MissionClock::run(const MissionSteps& steps) {
  if (waitForFleet()) {
    if (config_.mode == ClockMode::kLockstep) {
      runLockstep(steps);
    } else {
      runFreeRunning(steps);
    }
  }
  return phase();
}

bool MissionClock::waitForRejoin() {
  auto live = [](const UavRegistry& r) { return r.activeCount() > 0; };
  if (fleet_->read(live)) return true;
  spdlog::warn("no live UAV; waiting up to {:.0f} s for one to rejoin", config_.rejoin_timeout_s);
  const auto deadline = Clock::now() + seconds(config_.rejoin_timeout_s);
  while (!stop_requested_ && Clock::now() < deadline) {
    if (fleet_->waitUntil(live,
                          std::min(deadline, Clock::now() + std::chrono::milliseconds(200)))) {
      spdlog::info("a UAV rejoined; the mission carries on");
      return true;
    }
  }
  return fleet_->read(live);
}

bool MissionClock::end(const std::optional<MissionEnd>& end) {
  if (!end) return false;
  setPhase(end->phase, end->reason);
  return true;
}

bool MissionClock::abortIfOver() {
  std::string reason;
  if (!stop_requested_ && !waitForRejoin() && !stop_requested_) {
    reason = "fleet lost: no live UAV for " +
             std::to_string(static_cast<int>(config_.rejoin_timeout_s)) + " s";
  } else if (stop_requested_) {
    reason = endReason();
    if (reason.empty()) reason = "stopped";
  } else if (simTime() > config_.sim_timeout_s) {
    reason = "sim-time limit reached";
  } else {
    return false;
  }
  setPhase(MissionPhase::kAborted, reason);
  return true;
}

void MissionClock::sendTick(protocol::ClockTick tick) {
  const auto acked = acks_ ? acks_() : std::map<uint32_t, uint64_t>{};
  fleet_->read([&](const UavRegistry& r) {
    for (uint32_t id : r.activeIds()) {
      const auto a = acked.find(id);
      tick.plans.push_back({id, r.find(id)->plan_id, a == acked.end() ? 0 : a->second});
    }
  });
  if (!link_) return;
  if (auto e = link_->sendTick(tick)) spdlog::error("clock tick: {}", e->message());
}

void MissionClock::waitForStep(uint64_t step) {
  const auto lost_after = seconds(config_.lost_timeout_s);
  const std::string why = "held up step " + std::to_string(step) + " for " +
                          std::to_string(static_cast<int>(config_.lost_timeout_s)) + " s";
  // Silence is counted from when the station started waiting, and the station's own stalls
  // (SIGSTOP, swapping, a debugger) are taken out of it: a UAV is never lost for the time the
  // station was not listening.
  auto since = Clock::now();
  auto last_look = since;
  while (!stop_requested_) {
    const auto now = Clock::now();
    if (now - last_look > std::chrono::seconds(1)) since += now - last_look;
    last_look = now;
    if (fleet_->stepComplete(step, lost_after, since, why)) return;
    fleet_->waitUntil([&](const UavRegistry&) { return stop_requested_.load(); },
                      Clock::now() + std::chrono::milliseconds(50));
  }
}

void MissionClock::runLockstep(const MissionSteps& steps) {
  const int64_t step_ns = protocol::secondsToNs(config_.step_s);
  int64_t hold_ns = 0;
  for (;;) {
    if (abortIfOver()) return;
    protocol::ClockTick tick;
    ClockWallTime w;
    auto t0 = Clock::now();
    {
      std::lock_guard lock(mutex_);
      ++step_;
      sim_time_s_ += protocol::nsToSeconds(step_ns + hold_ns);
      tick.step_id = step_;
      tick.sim_time_ns = protocol::secondsToNs(sim_time_s_);
    }
    tick.step_ns = step_ns;
    tick.hold_ns = hold_ns;
    sendTick(tick);
    lap(t0, w.send);
    waitForStep(tick.step_id);
    lap(t0, w.wait_fleet);
    const double t = protocol::nsToSeconds(tick.sim_time_ns);
    if (steps.settle) steps.settle();
    lap(t0, w.settle);
    if (steps.record) steps.record(t);
    lap(t0, w.record);
    const std::optional<MissionEnd> over = steps.plan ? steps.plan(t) : std::nullopt;
    const double plan_s = lap(t0, w.plan);
    hold_ns = config_.charge_planning_time ? protocol::secondsToNs(plan_s) : 0;
    if (hold_ns > 0 && steps.charged) steps.charged(t, protocol::nsToSeconds(hold_ns));
    if (steps.after) steps.after(tick.step_id);
    lap(t0, w.after);
    addWallTime(w);
    if (end(over)) return;
  }
}

void MissionClock::addWallTime(const ClockWallTime& w) {
  std::lock_guard lock(mutex_);
  wall_.send += w.send;
  wall_.wait_fleet += w.wait_fleet;
  wall_.settle += w.settle;
  wall_.record += w.record;
  wall_.plan += w.plan;
  wall_.after += w.after;
  ++wall_.ticks;
}

void MissionClock::runFreeRunning(const MissionSteps& steps) {
  const double t0_sim = simTime();  // 0, or where a resumed mission left off
  const auto t_start = Clock::now();
  const auto period = seconds(config_.step_s / config_.time_scale);
  double last_sent = t0_sim;
  for (;;) {
    ClockWallTime w;
    auto t0 = Clock::now();
    fleet_->waitUntil([&](const UavRegistry&) { return stop_requested_.load(); },
                      Clock::now() + period);
    lap(t0, w.wait_fleet);
    protocol::ClockTick tick;
    double t = 0.0;
    {
      std::lock_guard lock(mutex_);
      // A resumed mission's clock goes on from where it left off, never back.
      sim_time_s_ = t0_sim + std::chrono::duration<double>(Clock::now() - t_start).count() *
                                 config_.time_scale;
      t = sim_time_s_;
    }
    if (abortIfOver()) return;
    {
      std::lock_guard lock(mutex_);
      tick.step_id = ++step_;
    }
    tick.sim_time_ns = protocol::secondsToNs(t);
    tick.step_ns = protocol::secondsToNs(t - last_sent);
    last_sent = t;
    t0 = Clock::now();
    sendTick(tick);
    lap(t0, w.send);
    if (steps.record) steps.record(t);
    lap(t0, w.record);
    const bool over = steps.plan && end(steps.plan(t));
    lap(t0, w.plan);
    if (!over && steps.after) steps.after(tick.step_id);
    lap(t0, w.after);
    addWallTime(w);
    if (over) return;
  }
}

}  // namespace gs::server
