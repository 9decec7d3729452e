#include "gs/sim/uav_client.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <deque>
#include <numbers>
#include <optional>
#include <thread>

#include "gs/sim/depth_camera.h"
#include "gs/sim/kinematics.h"
#include "gs/sim/raycast_scene.h"
#include "gs/sim/scenes.h"
#include "gs/sim/uav_state_file.h"
#include "uav_client_internal.h"

namespace gs::sim {
namespace {

using Clock = std::chrono::steady_clock;
using protocol::Reader;
using protocol::Writer;

}  // namespace

std::optional<RaycastScene> detail::loadRaycastScene(const UavClientConfig& config) {
  auto mesh = loadScene(config.scenario, config.scene_dir);
  if (!mesh) {
    spdlog::error("UAV {}: scene: {}", config.id, mesh.error().message());
    return std::nullopt;
  }
  auto scene = RaycastScene::build(*mesh);
  if (!scene) {
    spdlog::error("UAV {}: ray-cast scene: {}", config.id, scene.error().message());
    return std::nullopt;
  }
  return std::move(scene).value();
}

int UavClient::run() {
  if (config_.ros2) return runRos2();
  const auto& sc = config_.scenario;
  const uint32_t id = config_.id;
  auto scene = detail::loadRaycastScene(config_);
  if (!scene) return 2;
  DepthCameraConfig cam_cfg = depthCameraConfig(sc);
  cam_cfg.threads = config_.camera_threads;
  const DepthCamera camera(cam_cfg);
  const Eigen::Isometry3d T_B_C = T_B_C_forward();

  auto participant = protocol::Participant::create(config_.dds);
  if (!participant) {
    spdlog::error("UAV {}: DDS: {}", id, participant.error().message());
    return 2;
  }
  auto p = *participant;
  auto hello_w = Writer<protocol::UavHello>::create(p);
  auto frame_w = Writer<protocol::DepthFrame>::create(p);
  auto state_w = Writer<protocol::UavState>::create(p);
  auto step_w = Writer<protocol::StepDone>::create(p);
  auto tick_r = Reader<protocol::ClockTick>::create(p);
  auto plan_r = Reader<protocol::PathAssignment>::create(p);
  auto mission_r = Reader<protocol::MissionState>::create(p);
  for (const protocol::Status& s :
       {hello_w.status(), frame_w.status(), state_w.status(), step_w.status(), tick_r.status(),
        plan_r.status(), mission_r.status()}) {
    if (s) {
      spdlog::error("UAV {}: DDS endpoint: {}", id, s->message());
      return 2;
    }
  }

  // A restarted UAV resumes where it was, with the distance it had flown.
  UavPose start = config_.start;
  double distance_before = 0.0;
  if (!config_.state_file.empty() && std::filesystem::exists(config_.state_file)) {
    auto saved = loadUavState(config_.state_file, id, sc.bounds);
    if (!saved) {
      spdlog::error("UAV {}: {}", id, saved.error().message());
      return 2;
    }
    start = saved->pose;
    distance_before = saved->distance_flown_m;
    spdlog::info("UAV {}: resuming from {} ({:.1f} m flown before)", id,
                 config_.state_file.string(), distance_before);
  }

  protocol::UavHello hello;
  hello.uav_id = id;
  hello.camera = detail::cameraModel(cam_cfg, T_B_C);
  if (auto e = hello_w->write(hello)) {
    spdlog::error("UAV {}: hello: {}", id, e->message());
    return 2;
  }
  spdlog::info("UAV {} registered at ({:.1f}, {:.1f}, {:.1f}), waiting for the clock", id,
               start.position.x(), start.position.y(), start.position.z());

  UavKinematics kin(kinematicsConfig(sc), start, 0.0);
  kin.setPath(detail::yawSweep(start, config_.sweep_captures));
  uint64_t plan_id = 0, seq = 0, last_step = 0;
  uint64_t last_sent_seq = 0;  // newest frame the writer accepted
  uint64_t acked_seq = 0;      // newest frame the station said is journaled
  // Frames the station has not acknowledged (journaled) yet: a restarted station gets them
  // again. Bounded; the oldest go first.
  constexpr size_t kKeepUnacked = 64;
  std::deque<protocol::DepthFrame> unacked;
  bool resend_unacked = false;
  // Sends the kept frames not sent yet, oldest first, stopping at the first failed write: the
  // station acknowledges the newest frame journaled, so a frame must never overtake one that
  // did not go out (it would be acknowledged with it, and lost). A failed write (e.g. a
  // reliable writer blocked by a crashed station's reader) is retried at the next step.
  auto sendPending = [&] {
    size_t sent = 0;
    for (const auto& f : unacked) {
      if (f.seq <= last_sent_seq) continue;
      if (auto e = frame_w->write(f)) {
        spdlog::warn("UAV {}: frame {} not sent (again at the next step): {}", id, f.seq,
                     e->message());
        break;
      }
      last_sent_seq = f.seq;
      ++sent;
    }
    return sent;
  };
  double sim_time = 0.0;  // mission clock (kinematics time plus hover holds)
  double held = 0.0;      // sim seconds spent hovering while the station planned
  auto last_tick_wall = Clock::now();
  Clock::time_point last_hello{};  // none re-sent yet
  std::string station;             // the participant whose clock ticks are followed
  auto last_state_wall = Clock::now();

  // A restarted (resumed) station numbers its steps and plans afresh: whichever of its
  // messages comes first (a plan or a tick), follow it from then on.
  auto followStation = [&](const std::string& sender, uint64_t step) {
    if (sender.empty() || sender == station) return false;
    const bool restarted = !station.empty();
    if (restarted) {
      spdlog::warn("UAV {}: the station restarted; following its clock from step {}", id, step);
      last_step = 0;
      plan_id = 0;
      resend_unacked = true;
    }
    station = sender;
    return restarted;
  };
  auto takePlans = [&] {
    auto batch = plan_r->take();
    for (const auto& e : batch.rejected) spdlog::warn("UAV {}: plan refused: {}", id, e.message());
    for (size_t i = 0; i < batch.messages.size(); ++i) {
      const auto& pa = batch.messages[i];
      if (pa.uav_id != id) continue;
      followStation(batch.senders[i], last_step);
      if (pa.plan_id <= plan_id) continue;
      std::vector<Waypoint> path;
      for (const auto& w : pa.waypoints)
        path.push_back({w.position_W, w.yaw_rad, w.capture, w.hold_s});
      kin.setPath(std::move(path));
      plan_id = pa.plan_id;
      spdlog::debug("UAV {}: plan {} with {} waypoints", id, plan_id, pa.waypoints.size());
    }
  };
  auto currentState = [&]() {
    protocol::UavState s;
    s.uav_id = id;
    s.stamp_ns = protocol::secondsToNs(sim_time);
    s.T_W_B = protocol::Pose::fromIsometry(T_W_B(kin.pose()));
    s.status = kin.idle() ? protocol::UavStatus::kIdle : protocol::UavStatus::kFlying;
    s.plan_id = plan_id;
    s.waypoint_index = static_cast<uint32_t>(kin.nextWaypoint());
    s.distance_flown_m = distance_before + kin.distanceFlown();
    return s;
  };
  auto saveState = [&] {
    if (config_.state_file.empty()) return;
    if (auto e = saveUavState(config_.state_file,
                              {id, kin.pose(), distance_before + kin.distanceFlown()})) {
      spdlog::warn("UAV {}: {}", id, e->message());
    }
  };

  for (;;) {
    auto missions = mission_r->take();
    for (const auto& m : missions.messages) {
      if (m.phase == protocol::MissionPhase::kComplete) {
        saveState();
        spdlog::info("UAV {}: mission complete, {:.1f} m flown, {} frames, acknowledged up to {}",
                     id, distance_before + kin.distanceFlown(), seq, acked_seq);
        return 0;
      }
      if (m.phase == protocol::MissionPhase::kAborted) {
        spdlog::warn("UAV {}: mission aborted", id);
        return 1;
      }
    }
    takePlans();
    auto ticks = tick_r->take();
    std::optional<protocol::ClockTick> tick;
    for (size_t i = 0; i < ticks.messages.size(); ++i) {
      const auto& t = ticks.messages[i];
      if (followStation(ticks.senders[i], t.step_id)) tick.reset();
      if (t.step_id > last_step && (!tick || t.step_id > tick->step_id)) tick = t;
    }
    if (!tick) {
      // Between ticks (a long planning round, a stalled station) the state still goes out
      // once a second: it is how the station knows this UAV is alive, and re-admits it if it
      // declared it lost while it was not listening. The state is the one last acknowledged.
      if (Clock::now() - last_state_wall > std::chrono::seconds(1)) {
        if (auto e = state_w->write(currentState())) {
          spdlog::warn("UAV {}: state: {}", id, e->message());
        }
        last_state_wall = Clock::now();
      }
      if (Clock::now() - last_tick_wall >
          std::chrono::duration<double>(config_.station_timeout_s)) {
        spdlog::error("UAV {}: no clock tick from the station for {:.0f} s", id,
                      config_.station_timeout_s);
        return 2;
      }
      tick_r->waitForData(std::chrono::milliseconds(20));
      continue;
    }
    last_tick_wall = Clock::now();

    // Hold the plan the station says we have before simulating this step.
    uint64_t required = 0;
    bool listed = false;
    uint64_t station_acked = 0;
    for (const auto& ref : tick->plans) {
      if (ref.uav_id != id) continue;
      required = ref.plan_id;
      listed = true;
      station_acked = ref.frames_acked;
      acked_seq = std::max(acked_seq, ref.frames_acked);
      while (!unacked.empty() && unacked.front().seq <= ref.frames_acked) unacked.pop_front();
    }
    if (resend_unacked && listed) {
      // What the crashed station had not journaled is gone there: send it again, in order.
      last_sent_seq = std::min(last_sent_seq, station_acked);
      spdlog::info("UAV {}: sent {} unacknowledged frames again to the restarted station", id,
                   sendPending());
      resend_unacked = false;
    } else {
      sendPending();  // frames a failed write left behind go first, in order
    }
    // Not in the station's fleet (its hello was refused while an earlier process of this id
    // was still live, or the station restarted): say hello again, at most once a second.
    if (!listed && Clock::now() - last_hello > std::chrono::seconds(1)) {
      if (auto e = hello_w->write(hello)) spdlog::warn("UAV {}: hello: {}", id, e->message());
      if (last_hello != Clock::time_point{}) {
        spdlog::info("UAV {}: not in the station's fleet at step {}; hello again", id,
                     tick->step_id);
      }
      last_hello = Clock::now();
    }
    const auto wait_until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double>(config_.plan_wait_s));
    while (plan_id < required) {
      if (Clock::now() > wait_until) {
        spdlog::error("UAV {}: plan {} named by step {} never arrived", id, required,
                      tick->step_id);
        return 2;
      }
      plan_r->waitForData(std::chrono::milliseconds(20));
      takePlans();
    }

    const double target = protocol::nsToSeconds(tick->sim_time_ns);
    const double hold = protocol::nsToSeconds(tick->hold_ns);
    held += std::min(hold, std::max(0.0, target - sim_time));
    const double fly = std::max(0.0, target - held - kin.simTime());
    for (const auto& c : kin.step(fly)) {
      const auto image = camera.render(*scene, T_W_C(c.pose, T_B_C),
                                       detail::captureSeed(config_.seed, id, seq + 1));
      protocol::DepthFrame f;
      f.uav_id = id;
      f.seq = ++seq;
      f.stamp_ns = protocol::secondsToNs(c.time + held);
      f.T_W_B = protocol::Pose::fromIsometry(T_W_B(c.pose));
      f.image.width = static_cast<uint32_t>(image.width);
      f.image.height = static_cast<uint32_t>(image.height);
      f.image.depth_mm = toMillimetres(image);
      // Kept until acknowledged, sent or not: a restarted station gets it again.
      if (unacked.size() == kKeepUnacked) {
        spdlog::warn("UAV {}: {} frames unacknowledged; frame {} is no longer kept", id,
                     kKeepUnacked, unacked.front().seq);
        if (unacked.front().seq > last_sent_seq) last_sent_seq = unacked.front().seq;
        unacked.pop_front();
      }
      unacked.push_back(std::move(f));
      sendPending();
    }
    sim_time = std::max(sim_time, target);
    const auto state = currentState();
    if (auto e = state_w->write(state)) spdlog::warn("UAV {}: state: {}", id, e->message());
    last_state_wall = Clock::now();
    saveState();  // every step: a restart resumes at most one step behind
    // Announce only frames that went out: the station waits for every frame announced.
    protocol::StepDone done{id, tick->step_id, last_sent_seq, state};
    if (auto e = step_w->write(done)) spdlog::warn("UAV {}: step ack: {}", id, e->message());
    last_step = tick->step_id;
  }
}

}  // namespace gs::sim
