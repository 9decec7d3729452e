// uav-sim --ros2: the simulated UAV as a ROS 2 UAV would be, speaking only ROS 2 topics
// (gs/protocol/ros2/convert.h gives the formats). It follows the station's rt/clock (sim time,
// free-running), flies the newest rt/uav<k>/plan, and publishes every capture as a pose, a
// camera_info and a 16UC1 depth image of the same stamp, and its progress on rt/uav<k>/status.
// What the native loop adds and ROS 2 has no place for (lockstep acknowledgements, resending
// frames a crashed station did not journal) is not done here.

#include <spdlog/spdlog.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "gs/protocol/ros2/convert.h"
#include "gs/protocol/ros2/dds.h"
#include "gs/sim/depth_camera.h"
#include "gs/sim/kinematics.h"
#include "gs/sim/raycast_scene.h"
#include "gs/sim/scenes.h"
#include "gs/sim/uav_client.h"
#include "uav_client_internal.h"

namespace gs::sim {

namespace ros2 = protocol::ros2;
using Clock = std::chrono::steady_clock;

int UavClient::runRos2() {
  const auto& sc = config_.scenario;
  const uint32_t id = config_.id;
  auto scene = detail::loadRaycastScene(config_);
  if (!scene) return 2;
  DepthCameraConfig cam_cfg = depthCameraConfig(sc);
  cam_cfg.threads = config_.camera_threads;
  const DepthCamera camera(cam_cfg);
  const Eigen::Isometry3d T_B_C = T_B_C_forward();
  const protocol::CameraModel model = detail::cameraModel(cam_cfg, T_B_C);

  auto participant = protocol::Participant::create(config_.dds);
  if (!participant) {
    spdlog::error("UAV {}: DDS: {}", id, participant.error().message());
    return 2;
  }
  auto p = *participant;
  std::string ns = config_.ros2_ns;
  if (!ns.empty() && ns.back() != '/') ns += '/';
  const std::string me = ns + "uav" + std::to_string(id) + "/";
  // Reliable writers: they match the station's best-effort readers as well as reliable ones.
  const ros2::Ros2Qos sensor{true, false, 5};
  auto image_w =
      ros2::Ros2Writer<ros2::Image>::create(p, me + "camera/depth/image_rect_raw", sensor);
  auto info_w =
      ros2::Ros2Writer<ros2::CameraInfo>::create(p, me + "camera/depth/camera_info", sensor);
  auto pose_w = ros2::Ros2Writer<ros2::PoseStamped>::create(p, me + "pose", sensor);
  auto status_w =
      ros2::Ros2Writer<ros2::String>::create(p, me + "status", ros2::Ros2Qos::reliableDefault());
  auto clock_r = ros2::Ros2Reader<ros2::Clock>::create(p, ns + "clock", ros2::Ros2Qos::clock());
  auto plan_r = ros2::Ros2Reader<ros2::Path>::create(p, me + "plan", ros2::Ros2Qos::latched());
  auto mission_r =
      ros2::Ros2Reader<ros2::String>::create(p, ns + "gs/mission_state", ros2::Ros2Qos::latched());
  for (const protocol::Status& s :
       {image_w.status(), info_w.status(), pose_w.status(), status_w.status(), clock_r.status(),
        plan_r.status(), mission_r.status()}) {
    if (s) {
      spdlog::error("UAV {}: ROS 2 endpoint: {}", id, s->message());
      return 2;
    }
  }

  const UavPose start = config_.start;
  UavKinematics kin(kinematicsConfig(sc), start, 0.0);
  kin.setPath(detail::yawSweep(start, config_.sweep_captures));
  int64_t plan_stamp = 0;  // header.stamp of the plan flown: its identity
  uint64_t seq = 0;
  double sim_time = 0.0;
  bool clock_seen = false;
  auto last_clock_wall = Clock::now();
  auto last_status_wall = Clock::now() - std::chrono::seconds(10);
  spdlog::info(
      "UAV {} on ROS 2 (topics rt/{}...) at ({:.1f}, {:.1f}, {:.1f}), waiting for rt/{}clock", id,
      me, start.position.x(), start.position.y(), start.position.z(), ns);

  auto publishPose = [&](const Eigen::Isometry3d& T_W_B_now, double t) {
    const auto pose =
        ros2::toRosPose(protocol::Pose::fromIsometry(T_W_B_now), protocol::secondsToNs(t));
    if (auto e = pose_w->write(pose)) spdlog::warn("UAV {}: pose: {}", id, e->message());
  };
  auto publishStatus = [&] {
    ros2::UavReport r;
    r.status = kin.idle() ? protocol::UavStatus::kIdle : protocol::UavStatus::kFlying;
    r.plan_stamp_ns = plan_stamp;
    r.waypoint_index = static_cast<uint32_t>(kin.nextWaypoint());
    r.distance_flown_m = kin.distanceFlown();
    if (auto e = status_w->write(ros2::toRosStatus(r))) {
      spdlog::warn("UAV {}: status: {}", id, e->message());
    }
    last_status_wall = Clock::now();
  };
  std::string station;  // the participant whose plans are followed
  auto takePlans = [&] {
    auto batch = plan_r->take();
    for (size_t i = 0; i < batch.messages.size(); ++i) {
      const auto& path = batch.messages[i];
      const int64_t stamp = ros2::fromRosTime(path.header.stamp);
      // A resumed station goes on from its checkpoint's sim time, so its first plans may be
      // stamped before the last one of the station that crashed: follow the new one.
      if (!batch.senders[i].empty() && batch.senders[i] != station) {
        if (!station.empty()) {
          spdlog::warn("UAV {}: plans now come from another station participant (restarted)", id);
          plan_stamp = 0;
        }
        station = batch.senders[i];
      }
      if (stamp <= plan_stamp) continue;
      auto plan = ros2::fromRosPath(path, id, static_cast<uint64_t>(stamp));
      if (!plan) {
        spdlog::warn("UAV {}: plan refused: {}", id, plan.error().message());
        continue;
      }
      std::vector<Waypoint> waypoints;
      for (const auto& w : plan->waypoints) {
        waypoints.push_back({w.position_W, w.yaw_rad, w.capture, w.hold_s});
      }
      kin.setPath(std::move(waypoints));
      plan_stamp = stamp;
      spdlog::debug("UAV {}: plan of {} waypoints (stamp {})", id, plan->waypoints.size(), stamp);
    }
  };

  for (;;) {
    for (const auto& m : mission_r->take().messages) {
      const auto j = nlohmann::json::parse(m.data, nullptr, false);
      const std::string state = j.is_object() ? j.value("state", "") : "";
      if (state == "complete") {
        spdlog::info("UAV {}: mission complete, {:.1f} m flown, {} frames", id, kin.distanceFlown(),
                     seq);
        return 0;
      }
      if (state == "aborted") {
        spdlog::warn("UAV {}: mission aborted", id);
        return 1;
      }
    }
    takePlans();
    std::optional<int64_t> target_ns;
    for (const auto& c : clock_r->take().messages) {
      const int64_t t = ros2::fromRosTime(c.clock);
      if (!target_ns || t > *target_ns) target_ns = t;
    }
    if (!target_ns || protocol::nsToSeconds(*target_ns) <= sim_time) {
      // The camera_info says who we are until the station hears us: sent once a second.
      if (Clock::now() - last_status_wall > std::chrono::seconds(1)) {
        if (auto e =
                info_w->write(ros2::toRosCameraInfo(id, model, protocol::secondsToNs(sim_time)))) {
          spdlog::warn("UAV {}: camera_info: {}", id, e->message());
        }
        publishPose(T_W_B(kin.pose()), sim_time);
        publishStatus();
      }
      const double silent = std::chrono::duration<double>(Clock::now() - last_clock_wall).count();
      if (silent > config_.station_timeout_s) {
        spdlog::error("UAV {}: no rt/{}clock from the station for {:.0f} s", id, ns,
                      config_.station_timeout_s);
        return 2;
      }
      clock_r->waitForData(std::chrono::milliseconds(10));
      continue;
    }
    last_clock_wall = Clock::now();
    if (!clock_seen) {
      clock_seen = true;
      spdlog::info("UAV {}: station clock at {:.1f} s", id, protocol::nsToSeconds(*target_ns));
    }
    const double target = protocol::nsToSeconds(*target_ns);
    for (const auto& c : kin.step(std::max(0.0, target - kin.simTime()))) {
      const auto image = camera.render(*scene, T_W_C(c.pose, T_B_C),
                                       detail::captureSeed(config_.seed, id, seq + 1));
      ++seq;
      const int64_t stamp = protocol::secondsToNs(c.time);
      protocol::DepthImage depth;
      depth.width = static_cast<uint32_t>(image.width);
      depth.height = static_cast<uint32_t>(image.height);
      depth.depth_mm = toMillimetres(image);
      // Pose first: the station pairs each image with the pose of its stamp.
      publishPose(T_W_B(c.pose), c.time);
      if (auto e = info_w->write(ros2::toRosCameraInfo(id, model, stamp))) {
        spdlog::warn("UAV {}: camera_info: {}", id, e->message());
      }
      if (auto e = image_w->write(ros2::toRosDepth(id, depth, stamp))) {
        spdlog::warn("UAV {}: image {}: {}", id, seq, e->message());
      }
    }
    sim_time = std::max(sim_time, target);
    publishPose(T_W_B(kin.pose()), sim_time);
    publishStatus();
  }
}

}  // namespace gs::sim
