#include "gs/server/mission.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "gs/planner/mission_planner.h"
#include "gs/protocol/validation.h"
#include "gs/server/map_config.h"
#include "gs/server/thread_pool.h"

namespace gs::server {
namespace {

using protocol::MissionPhase;
using Clock = std::chrono::steady_clock;

planner::MissionPlannerConfig plannerConfig(const MissionConfig& mc) {
  const auto& s = mc.scenario;
  planner::MissionPlannerConfig c;
  c.delta_pose = s.planner.delta_pose;
  c.d_v = s.planner.d_v;
  c.d_v_max = s.planner.d_v_max;
  c.lambda_tc = s.planner.lambda_tc;
  c.lambda_ic = s.planner.lambda_ic;
  c.replan_fraction = s.planner.replan_fraction;
  c.aggregation_eps = s.planner.aggregation_eps;
  c.aggregation_angle_deg = s.planner.aggregation_angle_deg;
  c.collision_radius = s.uav.collision_radius;
  c.unknown_clearance = s.uav.unknownClearance();
  c.min_altitude = s.bounds.min.z() + s.uav.min_altitude;
  c.image_width = s.camera.width;
  c.image_height = s.camera.height;
  c.fx = s.camera.fx;
  c.fy = s.camera.fy;
  c.min_range = s.camera.min_range;
  c.max_range = s.camera.max_range;
  c.bounds.min = s.bounds.min;
  c.bounds.max = s.bounds.max;
  c.algorithm = mc.planner;
  c.horizon_clusters = s.planner.horizon_clusters;
  c.max_visits_per_ise = s.planner.max_visits_per_ise;
  c.fleet_allocation = s.planner.fleet_allocation;
  c.first_cluster = s.planner.first_cluster;
  c.frontier_shift = s.planner.frontier_shift;
  c.min_member_ises = s.planner.min_member_ises;
  c.seed = mc.seed;
  return c;
}

}  // namespace

Mission::Mission(MissionConfig config, EventBus* events)
    : config_(std::move(config)),
      events_(events),
      wall_start_(Clock::now()),
      mapper_(std::make_unique<mapping::Mapper>(
          mapperConfig(config_.scenario, config_.integration_threads))),
      hold_frames_(config_.clock == ClockMode::kLockstep) {
  pool_ = std::make_unique<ThreadPool>(std::max(1, config_.planner_threads));
  planner_ =
      std::make_unique<planner::MissionPlanner>(plannerConfig(config_), pool_->asParallelFor());
  FleetSeparationConfig sep;
  sep.enabled = config_.scenario.uav.separation;
  sep.free_running = config_.clock == ClockMode::kFreeRunning;
  sep.separation.min_separation = config_.scenario.uav.minSeparation();
  sep.separation.hard_separation = 2.0 * config_.scenario.uav.collision_radius;
  separation_ = std::make_unique<FleetSeparation>(config_.scenario, sep);
  worker_ = std::thread([this] { integrationWorker(); });
}

Mission::~Mission() {
  {
    std::lock_guard lock(queue_mutex_);
    shutdown_ = true;
  }
  queue_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

// ---------------------------------------------------------------- inputs

void Mission::onHello(const protocol::UavHello& hello) {
  std::lock_guard lock(mutex_);
  const auto* before = registry_.find(hello.uav_id);
  const bool is_new = before == nullptr;
  if (auto e = registry_.registerUav(hello)) {
    spdlog::warn("UAV {} refused: {}", hello.uav_id, e->message());
    if (events_) {
      events_->publish("uav_refused",
                       {{"uav", hello.uav_id}, {"field", e->field}, {"reason", e->reason}});
    }
    return;
  }
  last_heard_[hello.uav_id] = Clock::now();
  spdlog::info("UAV {} {}", hello.uav_id, is_new ? "registered" : "is back (re-registered)");
  last_seq_seen_.erase(hello.uav_id);
  if (events_) {
    events_->publish("uav", {{"uav", hello.uav_id}, {"event", is_new ? "registered" : "back"}});
  }
  cv_.notify_all();
}

protocol::Status Mission::onFrame(protocol::DepthFrame frame) {
  protocol::CameraModel camera;
  bool hold = false;
  {
    std::lock_guard lock(mutex_);
    hold = hold_frames_ && phase_ == MissionPhase::kRunning;
    ++stats_.frames_received;
    auto& seen = last_seq_seen_[frame.uav_id];
    seen = std::max(seen, frame.seq);
    if (auto e = registry_.acceptFrame(frame)) {
      ++stats_.frames_rejected;
      spdlog::warn("frame from UAV {} refused: {}", frame.uav_id, e->message());
      cv_.notify_all();
      return e;
    }
    camera = registry_.find(frame.uav_id)->camera;
    last_heard_[frame.uav_id] = Clock::now();
  }
  {
    std::lock_guard lock(queue_mutex_);
    auto& target = hold ? held_frames_ : queue_;
    if (target.size() >= config_.frame_queue) {
      std::lock_guard l2(mutex_);
      ++stats_.frames_dropped;
      spdlog::warn("integration behind: dropped frame {} of UAV {} ({} queued)", frame.seq,
                   frame.uav_id, target.size());
      return protocol::makeError("queue", "integration is behind; frame dropped");
    }
    target.push_back(QueuedFrame{std::move(frame), camera});
  }
  queue_cv_.notify_one();
  return std::nullopt;
}

void Mission::releaseHeldFrames() {
  {
    std::lock_guard lock(queue_mutex_);
    // Arrival order across UAVs depends on the network; integration order decides the exact
    // floating-point map, so a lockstep step integrates in (UAV, sequence) order.
    std::sort(
        held_frames_.begin(), held_frames_.end(), [](const QueuedFrame& a, const QueuedFrame& b) {
          return std::tie(a.frame.uav_id, a.frame.seq) < std::tie(b.frame.uav_id, b.frame.seq);
        });
    for (auto& f : held_frames_) queue_.push_back(std::move(f));
    held_frames_.clear();
  }
  queue_cv_.notify_all();
}

void Mission::onState(const protocol::UavState& state) {
  std::lock_guard lock(mutex_);
  auto* r = registry_.find(state.uav_id);
  if (!r || r->lost) return;
  if (auto e = registry_.updateState(state)) {
    spdlog::warn("state from UAV {} refused: {}", state.uav_id, e->message());
    return;
  }
  last_heard_[state.uav_id] = Clock::now();
}

void Mission::onStepDone(const protocol::StepDone& done) {
  std::lock_guard lock(mutex_);
  auto* r = registry_.find(done.uav_id);
  if (!r || r->lost) return;
  if (auto e = protocol::validate(done)) {
    spdlog::warn("step ack from UAV {} refused: {}", done.uav_id, e->message());
    return;
  }
  if (auto e = registry_.updateState(done.state)) {
    spdlog::warn("state in step ack from UAV {} refused: {}", done.uav_id, e->message());
    return;
  }
  r->last_step_done = std::max(r->last_step_done, done.step_id);
  r->last_frame_seq_announced = std::max(r->last_frame_seq_announced, done.last_frame_seq);
  last_heard_[done.uav_id] = Clock::now();
  cv_.notify_all();
}

void Mission::onUavGone(uint32_t uav_id) {
  std::lock_guard lock(mutex_);
  auto* r = registry_.find(uav_id);
  if (!r || r->lost) return;
  // After the end, UAV processes leaving is how a mission finishes, not a loss.
  if (phase_ == MissionPhase::kComplete || phase_ == MissionPhase::kAborted) {
    r->state.status = protocol::UavStatus::kDone;
    return;
  }
  markLostLocked(uav_id, "liveliness lease expired");
  cv_.notify_all();
}

void Mission::markLostLocked(uint32_t uav_id, const std::string& why) {
  auto* r = registry_.find(uav_id);
  if (!r) return;
  registry_.markLost(uav_id);
  spdlog::warn("UAV {} lost ({}); its clusters return to the pool", uav_id, why);
  if (events_) {
    events_->publish("uav", {{"uav", uav_id}, {"event", "lost"}, {"clusters", r->clusters}});
  }
  r->clusters.clear();
  r->scheduled_ises.clear();
}

void Mission::onRejected(const std::string& topic, const protocol::Error& error) {
  spdlog::warn("{} sample refused: {}", topic, error.message());
  if (events_) {
    events_->publish("rejected",
                     {{"topic", topic}, {"field", error.field}, {"reason", error.reason}});
  }
  std::lock_guard lock(mutex_);
  if (topic == "DepthFrame") ++stats_.frames_rejected;
}

// ---------------------------------------------------------------- integration

void Mission::integrationWorker() {
  for (;;) {
    QueuedFrame item;
    {
      std::unique_lock lock(queue_mutex_);
      queue_cv_.wait(lock, [&] { return shutdown_ || !queue_.empty(); });
      if (shutdown_) return;
      item = std::move(queue_.front());
      queue_.pop_front();
      integrating_ = true;
    }
    const auto& f = item.frame;
    const auto& cam = item.camera;
    const Eigen::Isometry3d T_W_C = f.T_W_B.isometry() * cam.T_B_C.isometry();
    mapping::DepthFrame df;
    df.width = static_cast<int>(f.image.width);
    df.height = static_cast<int>(f.image.height);
    df.depth_mm = f.image.depth_mm;
    df.intrinsics = {cam.fx, cam.fy, cam.cx, cam.cy, cam.min_range_m, cam.max_range_m};
    df.T_W_C = T_W_C;
    mapping::IntegrationResult result;
    {
      std::unique_lock map_lock(map_mutex_);
      result = mapper_->integrate(df);
      changed_since_plan_.insert(changed_since_plan_.end(), result.changed_blocks.begin(),
                                 result.changed_blocks.end());
    }
    {
      std::lock_guard lock(mutex_);
      if (result.ok()) {
        ++stats_.frames_integrated;
        stats_.integration_ms.push_back(result.stats.milliseconds);
      } else {
        ++stats_.frames_rejected;
        spdlog::warn("frame {} of UAV {} refused by the map: {}", f.seq, f.uav_id,
                     result.status.message);
      }
    }
    if (events_ && result.ok()) {
      events_->publish("frame", {{"uav", f.uav_id},
                                 {"seq", f.seq},
                                 {"blocks", result.changed_blocks.size()},
                                 {"ms", result.stats.milliseconds}});
    }
    {
      std::lock_guard lock(queue_mutex_);
      integrating_ = false;
    }
    queue_cv_.notify_all();
    cv_.notify_all();
  }
}

void Mission::waitForIntegrationIdle() {
  std::unique_lock lock(queue_mutex_);
  queue_cv_.wait(lock, [&] { return shutdown_ || (queue_.empty() && !integrating_); });
}

// ---------------------------------------------------------------- state machine

void Mission::setPhase(MissionPhase phase, const std::string& reason) {
  if (phase_ == phase) return;
  phase_ = phase;
  if (!reason.empty()) end_reason_ = reason;
  spdlog::info("mission {}{}", protocol::toString(phase), reason.empty() ? "" : ": " + reason);
  if (events_) {
    events_->publish(
        "mission", {{"state", protocol::toString(phase)}, {"reason", reason}, {"t", sim_time_s_}});
  }
}

MissionPhase Mission::phase() const {
  std::lock_guard lock(mutex_);
  return phase_;
}

void Mission::requestStop(const std::string& reason) {
  std::lock_guard lock(mutex_);
  stop_requested_ = true;
  if (end_reason_.empty()) end_reason_ = reason;
  cv_.notify_all();
}

std::optional<ApiError> Mission::startMission() {
  std::lock_guard lock(mutex_);
  if (phase_ != MissionPhase::kWaiting) {
    return ApiError{409, "state", "mission is already " + std::string(protocol::toString(phase_))};
  }
  if (registry_.activeCount() == 0) {
    return ApiError{409, "uavs", "no UAV has registered yet"};
  }
  start_requested_ = true;
  cv_.notify_all();
  return std::nullopt;
}

std::optional<ApiError> Mission::stopMission() {
  {
    std::lock_guard lock(mutex_);
    if (phase_ == MissionPhase::kComplete || phase_ == MissionPhase::kAborted) {
      return ApiError{409, "state", "mission already ended"};
    }
  }
  requestStop("stopped over REST");
  return std::nullopt;
}

bool Mission::waitForFleet() {
  std::unique_lock lock(mutex_);
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(config_.start_timeout_s));
  while (!stop_requested_) {
    if (start_requested_ ||
        registry_.activeCount() >= static_cast<size_t>(std::max(1, config_.expected_uavs))) {
      setPhase(MissionPhase::kRunning, "");
      return true;
    }
    if (cv_.wait_until(lock, deadline) == std::cv_status::timeout) {
      setPhase(MissionPhase::kAborted, "timed out waiting for " +
                                           std::to_string(config_.expected_uavs) + " UAVs (" +
                                           std::to_string(registry_.activeCount()) + " came)");
      return false;
    }
  }
  setPhase(MissionPhase::kAborted, end_reason_.empty() ? "stopped" : end_reason_);
  return false;
}

MissionPhase Mission::run() {
  wall_start_ = Clock::now();
  if (waitForFleet()) {
    if (config_.clock == ClockMode::kLockstep) {
      runLockstep();
    } else {
      runFreeRunning();
    }
  }
  releaseHeldFrames();
  waitForIntegrationIdle();
  publishMissionState();
  if (!config_.out_dir.empty()) {
    if (auto e = writeOutputs(config_.out_dir)) {
      spdlog::error("writing outputs to {} failed: {}", config_.out_dir.string(), e->message());
    } else {
      spdlog::info("outputs written to {}", config_.out_dir.string());
    }
  }
  return phase();
}

void Mission::waitForStep(uint64_t step) {
  std::unique_lock lock(mutex_);
  const auto lost_after = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.lost_timeout_s));
  for (;;) {
    if (stop_requested_) return;
    bool all = true;
    const auto now = Clock::now();
    for (uint32_t id : registry_.activeIds()) {
      const auto* r = registry_.find(id);
      const bool acked = r->last_step_done >= step;
      const bool frames_in = last_seq_seen_[id] >= r->last_frame_seq_announced;
      if (acked && frames_in) continue;
      all = false;
      if (now - last_heard_[id] > lost_after) {
        markLostLocked(id, "silent for " + std::to_string(config_.lost_timeout_s) + " s at step " +
                               std::to_string(step));
      }
    }
    if (all) return;
    cv_.wait_for(lock, std::chrono::milliseconds(50));
  }
}

bool Mission::abortIfOverLocked() {
  if (stop_requested_) {
    setPhase(MissionPhase::kAborted, end_reason_.empty() ? "stopped" : end_reason_);
  } else if (registry_.activeCount() == 0) {
    setPhase(MissionPhase::kAborted, "every UAV was lost");
  } else if (sim_time_s_ > config_.scenario.timeout_s) {
    setPhase(MissionPhase::kAborted, "sim-time limit reached");
  } else {
    return false;
  }
  return true;
}

void Mission::runLockstep() {
  const int64_t step_ns = protocol::secondsToNs(config_.step_s);
  int64_t hold_ns = 0;
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      if (abortIfOverLocked()) return;
      ++step_;
      sim_time_s_ += protocol::nsToSeconds(step_ns + hold_ns);
    }
    protocol::ClockTick tick;
    tick.step_id = step_;
    tick.step_ns = step_ns;
    tick.hold_ns = hold_ns;
    tick.sim_time_ns = protocol::secondsToNs(sim_time_s_);
    {
      std::lock_guard lock(mutex_);
      for (uint32_t id : registry_.activeIds()) {
        tick.plans.push_back({id, registry_.find(id)->plan_id});
      }
    }
    if (link_) {
      if (auto e = link_->sendTick(tick)) spdlog::error("clock tick: {}", e->message());
    }
    waitForStep(step_);
    releaseHeldFrames();
    waitForIntegrationIdle();
    recordSamples(sim_time_s_);
    const auto t0 = Clock::now();
    const bool complete = planStep(sim_time_s_);
    const double plan_s = std::chrono::duration<double>(Clock::now() - t0).count();
    hold_ns = config_.charge_planning_time ? protocol::secondsToNs(plan_s) : 0;
    if (hold_ns > 0) {
      std::lock_guard lock(mutex_);
      separation_->delayAll(sim_time_s_, protocol::nsToSeconds(hold_ns));
    }
    if (step_ % 25 == 0) publishMissionState();
    maybeWriteMeshSnapshot();
    if (complete) {
      std::lock_guard lock(mutex_);
      completion_time_s_ = sim_time_s_;
      setPhase(MissionPhase::kComplete, "no reachable ISE left");
      return;
    }
  }
}

void Mission::runFreeRunning() {
  // Sim time follows the wall clock; the fleet is not waited for, so planning time is
  // naturally spent by UAVs flying on (as in a real flight).
  const auto t_start = Clock::now();
  const auto period = std::chrono::duration<double>(config_.step_s / config_.time_scale);
  double last_sent = 0.0;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      cv_.wait_for(lock, std::chrono::duration_cast<Clock::duration>(period));
      const double wall = std::chrono::duration<double>(Clock::now() - t_start).count();
      sim_time_s_ = wall * config_.time_scale;
      if (abortIfOverLocked()) return;
      ++step_;
    }
    protocol::ClockTick tick;
    tick.step_id = step_;
    tick.sim_time_ns = protocol::secondsToNs(sim_time_s_);
    tick.step_ns = protocol::secondsToNs(sim_time_s_ - last_sent);
    last_sent = sim_time_s_;
    if (link_) link_->sendTick(tick);
    recordSamples(sim_time_s_);
    if (planStep(sim_time_s_)) {
      std::lock_guard lock(mutex_);
      completion_time_s_ = sim_time_s_;
      setPhase(MissionPhase::kComplete, "no reachable ISE left");
      return;
    }
    if (step_ % 25 == 0) publishMissionState();
    maybeWriteMeshSnapshot();
  }
}

void Mission::recordSamples(double sim_time_s) {
  std::lock_guard lock(mutex_);
  for (uint32_t id : registry_.activeIds()) {
    const UavRecord* r = registry_.find(id);
    if (!r->state_received) continue;  // no pose yet: not at the origin
    const auto& st = r->state;
    const auto& p = st.T_W_B.translation;
    samples_.push_back({id, sim_time_s, p.x(), p.y(), p.z(), yawOf(st.T_W_B.rotation)});
  }
}

// ---------------------------------------------------------------- planning

bool Mission::planStep(double sim_time_s) {
  std::vector<planner::UavPlanningInput> inputs;
  bool any_needs = false;
  bool all_idle = true;
  bool all_stale = true;
  {
    std::shared_lock map_lock(map_mutex_);
    std::lock_guard lock(mutex_);
    for (uint32_t id : registry_.activeIds()) {
      const auto* r = registry_.find(id);
      planner::UavPlanningInput in;
      in.id = id;
      in.pose.position_W = r->state.T_W_B.translation;
      in.pose.yaw = yawOf(r->state.T_W_B.rotation);
      in.scheduled_ises = r->scheduled_ises;
      // A UAV is idle once it reports idle having received our newest plan for it (or
      // finished its start-up sweep before any plan).
      const bool idle = r->state_received && r->state.status == protocol::UavStatus::kIdle &&
                        r->state.plan_id == r->plan_id;
      const bool drained =
          !r->scheduled_ises.empty() && planner_->shouldReplan(r->scheduled_ises, mapper_->ises());
      // An idle UAV that was given nothing is asked again only once the map has changed.
      const bool stale = idle && r->plan_id != 0 && r->plan.empty() &&
                         stats_.frames_integrated == r->frames_at_plan;
      in.needs_plan = (idle && !stale) || drained;
      in.finished_plan = idle && r->plan_id != 0 && !r->plan.empty();
      all_idle = all_idle && idle;
      all_stale = all_stale && stale;
      any_needs = any_needs || in.needs_plan;
      inputs.push_back(std::move(in));
    }
  }
  // Every UAV idle with nothing to do and nothing new mapped: no reachable work is left.
  if (!any_needs) return all_idle && all_stale;

  planner::FleetPlan plan;
  {
    // Exclusive: the planner takes the changed-block list, and integration must not change
    // the map under a running round.
    std::unique_lock map_lock(map_mutex_);
    planner_->mapChanged(changed_since_plan_);
    changed_since_plan_.clear();
    plan = planner_->plan(*mapper_, inputs);
  }
  {
    std::lock_guard lock(mutex_);
    ++stats_.replans;
    stats_.planning_ms.push_back(plan.ms_total);
    ises_unreachable_ = plan.ises_unreachable;
    ises_reachable_ = plan.ises - plan.ises_unreachable;
  }
  bool any_work = false;
  std::string per_uav;
  for (const auto& p : plan.paths) {
    any_work = any_work || !p.waypoints.empty();
    per_uav += " uav" + std::to_string(p.id) + ":" + std::to_string(p.clusters.size()) + "c/" +
               std::to_string(p.waypoints.size()) + "w(a" + std::to_string(p.allocated_clusters) +
               ",r" + std::to_string(p.reachable_clusters) + (p.blocked ? ",blocked" : "") +
               (p.recovery_sweep ? ",sweep" : "") + ")";
  }
  const bool complete = all_idle && plan.nothing_left && !any_work;
  if (!complete) publishPlans(plan);
  spdlog::info(
      "t={:.1f}s plan #{}: {} ISEs ({} unreachable: {} no pose, {} no path, {} given up; {} "
      "held), {} viewpoints, {} clusters, {:.0f} ms;{}",
      sim_time_s, stats_.replans, plan.ises, plan.ises_unreachable, plan.ises_no_pose,
      plan.ises_unreached, plan.ises_given_up, plan.ises_held, plan.viewpoints.size(),
      plan.clusters.size(), plan.ms_total, per_uav);
  return complete;
}

}  // namespace gs::server
