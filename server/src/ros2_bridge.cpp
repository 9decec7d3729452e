#include "gs/server/ros2_bridge.h"

#include <spdlog/spdlog.h>

#include <optional>

#include "gs/protocol/ros2/convert.h"

namespace gs::server {

namespace ros2 = protocol::ros2;
using Clock = std::chrono::steady_clock;
using ros2::Ros2Qos;
using ros2::Ros2Reader;
using ros2::Ros2Writer;

namespace {

constexpr size_t kPendingImages = 8;       // per UAV, waiting for their pose
constexpr size_t kPoseHistory = 64;        // per UAV, for pairing images with poses
constexpr size_t kPlanStamps = 32;         // per UAV, plan stamp -> plan id
constexpr size_t kMeshChunksMax = 64;      // the mesh writer's history: one update's samples
constexpr int64_t kStampMatchNs = 500000;  // an image and its pose: the same stamp +- 0.5 ms

std::string uavTopic(const std::string& ns, uint32_t id, const char* name) {
  return ns + "uav" + std::to_string(id) + "/" + name;
}

protocol::UavStatus nativeStatus(protocol::UavStatus reported) {
  // A ROS 2 UAV's "done" (its plan flown to the end) is what a native UAV calls idle.
  return reported == protocol::UavStatus::kDone ? protocol::UavStatus::kIdle : reported;
}

}  // namespace

struct Ros2Bridge::UavInput {
  UavInput(Ros2Reader<ros2::Image> i, Ros2Reader<ros2::CameraInfo> c,
           Ros2Reader<ros2::PoseStamped> p, Ros2Reader<ros2::String> s, Ros2Writer<ros2::Path> w)
      : images(std::move(i)),
        infos(std::move(c)),
        poses(std::move(p)),
        statuses(std::move(s)),
        plan(std::move(w)) {}

  Ros2Reader<ros2::Image> images;
  Ros2Reader<ros2::CameraInfo> infos;
  Ros2Reader<ros2::PoseStamped> poses;
  Ros2Reader<ros2::String> statuses;
  Ros2Writer<ros2::Path> plan;

  // What the bridge knows of this UAV (read loop only).
  bool hello_sent = false;
  bool gone = false;  // reported lost; the next CameraInfo registers it again
  Clock::time_point last_hello{};
  std::string sender;  // participant of the hello
  std::deque<std::pair<int64_t, protocol::Pose>> pose_history;
  struct Pending {
    ros2::Image image;
    std::string sender;
    Clock::time_point arrived;
  };
  std::deque<Pending> pending;
  // Poses of this UAV that came on rt/tf (map -> uav<k>/base_link), with their senders.
  std::vector<std::pair<ros2::PoseStamped, std::string>> tf_poses;
  bool have_pose = false;
  Clock::time_point last_pose_wall{};
  ros2::UavReport report;
  uint64_t seq = 0;
  struct Refusals {
    Clock::time_point last_log{};
    uint64_t unlogged = 0;
  };
  std::map<std::string, Refusals> refusals;  // per topic
};

struct Ros2Bridge::Endpoints {
  std::shared_ptr<protocol::Participant> participant;
  std::vector<std::unique_ptr<UavInput>> uavs;
  Ros2Writer<ros2::Clock> clock;
  Ros2Writer<ros2::TFMessage> tf;
  Ros2Reader<ros2::TFMessage> tf_in;  // UAVs that give their pose as tf
  Ros2Writer<ros2::Marker> ises;
  Ros2Writer<ros2::MarkerArray> mesh;
  Ros2Writer<ros2::String> mission_state;
  std::optional<protocol::WaitSet> inputs;  // every reader: the loop wakes on any input
};

protocol::Result<std::unique_ptr<Ros2Bridge>> Ros2Bridge::create(
    std::shared_ptr<protocol::Participant> participant, Ros2BridgeConfig config, Mission* mission,
    FleetLink* native) {
  if (!participant || !mission) return protocol::makeError("ros2", "no participant or mission");
  if (!config.ns.empty()) {
    if (config.ns.back() != '/') config.ns += '/';
    if (auto e = ros2::validateRosName(config.ns.substr(0, config.ns.size() - 1))) {
      return protocol::makeError("ros2_namespace", e->reason);
    }
  }
  if (config.uavs > protocol::ValidationLimits{}.max_uav_id + 1) {
    return protocol::makeError("ros2_uavs", "more UAVs than ids");
  }
  auto p = participant;
  const std::string& ns = config.ns;
  auto clock = Ros2Writer<ros2::Clock>::create(p, ns + "clock", Ros2Qos::clock());
  auto tf = Ros2Writer<ros2::TFMessage>::create(p, "tf", Ros2Qos::tf());
  Ros2Qos tf_in_qos = Ros2Qos::tf();
  tf_in_qos.ignore_own = true;  // not the station's own map -> uav<k>/base_link
  auto tf_in = Ros2Reader<ros2::TFMessage>::create(p, "tf", tf_in_qos);
  auto ises = Ros2Writer<ros2::Marker>::create(p, ns + "gs/ises", Ros2Qos::latched());
  auto mesh = Ros2Writer<ros2::MarkerArray>::create(
      p, ns + "gs/mesh", Ros2Qos{true, true, static_cast<uint32_t>(kMeshChunksMax)});
  auto state = Ros2Writer<ros2::String>::create(p, ns + "gs/mission_state", Ros2Qos::latched());
  for (const protocol::Status& s : {clock.status(), tf.status(), tf_in.status(), ises.status(),
                                    mesh.status(), state.status()}) {
    if (s) return *s;
  }
  auto ep = std::unique_ptr<Endpoints>(new Endpoints{p,
                                                     {},
                                                     std::move(clock).value(),
                                                     std::move(tf).value(),
                                                     std::move(tf_in).value(),
                                                     std::move(ises).value(),
                                                     std::move(mesh).value(),
                                                     std::move(state).value(),
                                                     std::nullopt});
  for (uint32_t id = 0; id < config.uavs; ++id) {
    auto images = Ros2Reader<ros2::Image>::create(
        p, uavTopic(ns, id, "camera/depth/image_rect_raw"), Ros2Qos::sensorData());
    auto infos = Ros2Reader<ros2::CameraInfo>::create(
        p, uavTopic(ns, id, "camera/depth/camera_info"), Ros2Qos::sensorData());
    auto poses =
        Ros2Reader<ros2::PoseStamped>::create(p, uavTopic(ns, id, "pose"), Ros2Qos::sensorData());
    auto statuses =
        Ros2Reader<ros2::String>::create(p, uavTopic(ns, id, "status"), Ros2Qos::reliableDefault());
    auto plan = Ros2Writer<ros2::Path>::create(p, uavTopic(ns, id, "plan"), Ros2Qos::latched());
    for (const protocol::Status& s :
         {images.status(), infos.status(), poses.status(), statuses.status(), plan.status()}) {
      if (s) return *s;
    }
    ep->uavs.push_back(std::make_unique<UavInput>(
        std::move(images).value(), std::move(infos).value(), std::move(poses).value(),
        std::move(statuses).value(), std::move(plan).value()));
  }
  auto inputs = protocol::WaitSet::create(p);
  if (!inputs.ok()) return inputs.error();
  if (auto e = inputs->attach(ep->tf_in)) return *e;
  for (const auto& u : ep->uavs) {
    for (const protocol::Status& e : {inputs->attach(u->images), inputs->attach(u->infos),
                                      inputs->attach(u->poses), inputs->attach(u->statuses)}) {
      if (e) return *e;
    }
  }
  ep->inputs.emplace(std::move(inputs).value());
  return std::unique_ptr<Ros2Bridge>(
      new Ros2Bridge(std::move(config), mission, native, std::move(ep)));
}

Ros2Bridge::Ros2Bridge(Ros2BridgeConfig config, Mission* mission, FleetLink* native,
                       std::unique_ptr<Endpoints> endpoints)
    : config_(std::move(config)), mission_(mission), native_(native), ep_(std::move(endpoints)) {}

Ros2Bridge::~Ros2Bridge() { stop(); }

void Ros2Bridge::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { readLoop(); });
  outputs_thread_ = std::thread([this] { outputsLoop(); });
}

void Ros2Bridge::stop() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
  if (outputs_thread_.joinable()) outputs_thread_.join();
  // The last word (complete / aborted) and the final mesh reach every ROS 2 reader before
  // the station goes.
  publishOutputs(true);
  ep_->mission_state.waitForAcks(std::chrono::seconds(2));
}

// ---------------------------------------------------------------- station -> ROS 2

protocol::Status Ros2Bridge::sendPlan(const protocol::PathAssignment& plan) {
  protocol::Status native_status;
  if (native_) native_status = native_->sendPlan(plan);
  if (plan.uav_id >= ep_->uavs.size()) return native_status;
  int64_t stamp = 0;
  {
    std::lock_guard lock(send_mutex_);
    auto& stamps = plan_stamps_[plan.uav_id];
    // The plan's identity on the ROS 2 wire: strictly increasing per UAV.
    stamp = std::max(sim_time_ns_, stamps.empty() ? int64_t{1} : stamps.back().first + 1);
    stamps.emplace_back(stamp, plan.plan_id);
    while (stamps.size() > kPlanStamps) stamps.pop_front();
  }
  auto e = ep_->uavs[plan.uav_id]->plan.write(ros2::toRosPath(plan, stamp));
  return native_status ? native_status : e;
}

protocol::Status Ros2Bridge::sendTick(const protocol::ClockTick& tick) {
  protocol::Status native_status;
  if (native_) native_status = native_->sendTick(tick);
  {
    std::lock_guard lock(send_mutex_);
    sim_time_ns_ = std::max(sim_time_ns_, tick.sim_time_ns);
  }
  auto e = ep_->clock.write(ros2::Clock{ros2::toRosTime(tick.sim_time_ns)});
  return native_status ? native_status : e;
}

protocol::Status Ros2Bridge::sendMissionState(const protocol::MissionState& state) {
  protocol::Status native_status;
  if (native_) native_status = native_->sendMissionState(state);
  {
    std::lock_guard lock(send_mutex_);
    sim_time_ns_ = std::max(sim_time_ns_, state.sim_time_ns);
  }
  // The status JSON, as REST serves it: ROS 2 UAVs learn the mission's end from it.
  auto e = ep_->mission_state.write(ros2::String{mission_->status().dump()});
  return native_status ? native_status : e;
}

void Ros2Bridge::publishOutputs(bool with_mesh) {
  const MissionView& view = mission_->view();
  ros2::TFMessage tf;
  for (const auto& u : view.uavPoses()) {
    tf.transforms.push_back(ros2::toRosTransform(u.id, u.T_W_B, u.stamp_ns));
  }
  int64_t now_ns = 0;
  {
    std::lock_guard lock(send_mutex_);
    now_ns = sim_time_ns_;
  }
  if (!tf.transforms.empty()) ep_->tf.write(tf);

  const nlohmann::json ises = view.ises();
  ros2::Marker m;
  m.header = {ros2::toRosTime(now_ns), ros2::kWorldFrame};
  m.ns = "ises";
  m.type = ros2::Marker::kPoints;
  const double voxel = ises.value("voxel", 0.1);
  m.scale = {voxel, voxel, voxel};
  m.color = {1.0f, 0.2f, 0.1f, 1.0f};
  for (const auto& c : ises.value("centres", nlohmann::json::array())) {
    m.points.push_back({c[0].get<double>(), c[1].get<double>(), c[2].get<double>()});
  }
  ep_->ises.write(m);
  ep_->mission_state.write(ros2::String{mission_->status().dump()});

  if (!with_mesh) return;
  const mapping::Mesh mesh = view.mesh();
  const size_t per_chunk = std::max<size_t>(1, config_.mesh_chunk_triangles);
  const size_t chunks =
      std::min(kMeshChunksMax, (mesh.triangles.size() + per_chunk - 1) / per_chunk);
  if (chunks * per_chunk < mesh.triangles.size()) {
    spdlog::warn("ROS 2 mesh: {} triangles, only the first {} are published", mesh.triangles.size(),
                 chunks * per_chunk);
  }
  for (size_t c = 0; c < std::max<size_t>(chunks, 1); ++c) {
    ros2::MarkerArray array;
    if (c == 0) {
      ros2::Marker clear;  // the previous mesh's chunks go first
      clear.header = {ros2::toRosTime(now_ns), ros2::kWorldFrame};
      clear.ns = "mesh";
      clear.action = ros2::Marker::kDeleteAll;
      array.markers.push_back(clear);
    }
    if (c < chunks) {
      ros2::Marker t;
      t.header = {ros2::toRosTime(now_ns), ros2::kWorldFrame};
      t.ns = "mesh";
      t.id = static_cast<int32_t>(c);
      t.type = ros2::Marker::kTriangleList;
      t.scale = {1, 1, 1};
      t.color = {0.7f, 0.7f, 0.75f, 1.0f};
      const size_t end = std::min(mesh.triangles.size(), (c + 1) * per_chunk);
      t.points.reserve(3 * (end - c * per_chunk));
      for (size_t i = c * per_chunk; i < end; ++i) {
        for (uint32_t v : mesh.triangles[i]) {
          const Eigen::Vector3f& p = mesh.vertices[v];
          t.points.push_back({p.x(), p.y(), p.z()});
        }
      }
      array.markers.push_back(std::move(t));
    }
    if (auto e = ep_->mesh.write(array)) {
      spdlog::warn("ROS 2 mesh: {}", e->message());
      break;
    }
  }
}

// ---------------------------------------------------------------- ROS 2 -> station

void Ros2Bridge::refuse(uint32_t id, const std::string& topic, const protocol::Error& error) {
  UavInput& u = *ep_->uavs[id];
  // Images count as refused frames, as on the native wire (mission metrics); the rest is
  // reported at most every 2 s per UAV and topic: a misconfigured UAV repeats the same bad field at
  // sensor rate.
  if (topic == "image") {
    protocol::Error named = error;
    named.reason = "from ROS 2 UAV " + std::to_string(id) + ": " + error.reason;
    mission_->onRejected("DepthFrame", named);
    return;
  }
  UavInput::Refusals& r = u.refusals[topic];
  const auto now = Clock::now();
  if (now - r.last_log < std::chrono::seconds(2)) {
    ++r.unlogged;
    return;
  }
  protocol::Error named = error;
  if (r.unlogged > 0) {
    named.reason += " (and " + std::to_string(r.unlogged) + " more since the last report)";
  }
  mission_->onRejected("ROS 2 UAV " + std::to_string(id) + " " + topic, named);
  r.last_log = now;
  r.unlogged = 0;
}

bool Ros2Bridge::readUav(uint32_t id) {
  UavInput& u = *ep_->uavs[id];
  const protocol::ValidationLimits& limits = ep_->participant->config().limits;
  bool any = false;
  const auto now = Clock::now();

  auto infos = u.infos.take(4);
  any = any || !infos.empty();
  for (size_t i = 0; i < infos.messages.size(); ++i) {
    // Registers once, and again after the UAV was lost; attempts at most once a second.
    if ((u.hello_sent && !u.gone) || now - u.last_hello < std::chrono::seconds(1)) continue;
    u.last_hello = now;
    auto camera = ros2::fromRosCameraInfo(infos.messages[i], config_.mounting, limits);
    if (!camera) {
      refuse(id, "camera_info", camera.error());
      continue;
    }
    protocol::UavHello hello;
    hello.uav_id = id;
    hello.camera = *camera;
    mission_->onHello(hello, infos.senders[i]);
    // Refused hellos (another participant holds the id, a changed camera) are logged by the
    // mission and tried again.
    if (!mission_->uav(static_cast<int>(id))) continue;
    u.hello_sent = true;
    u.gone = false;
    u.sender = infos.senders[i];
    u.seq = 0;               // a registration starts the UAV's frame numbers afresh
    u.pose_history.clear();  // poses from before it was bound to its participant
    spdlog::info("ROS 2 UAV {} registered ({}x{} camera)", id, camera->width, camera->height);
  }

  auto sendState = [&](const std::string& sender) {
    if (!u.hello_sent || !u.have_pose) return;
    protocol::UavState s;
    s.uav_id = id;
    s.stamp_ns = u.pose_history.back().first;
    s.T_W_B = u.pose_history.back().second;
    s.status = nativeStatus(u.report.status);
    {
      std::lock_guard lock(send_mutex_);
      for (const auto& [stamp, plan_id] : plan_stamps_[id]) {
        if (stamp == u.report.plan_stamp_ns) s.plan_id = plan_id;
      }
    }
    s.waypoint_index = u.report.waypoint_index;
    s.distance_flown_m = u.report.distance_flown_m;
    mission_->onState(s, sender);
  };

  auto poses = u.poses.take(16);
  any = any || !poses.empty() || !u.tf_poses.empty();
  for (size_t i = 0; i < poses.messages.size(); ++i) {
    u.tf_poses.emplace_back(std::move(poses.messages[i]), poses.senders[i]);  // one queue
  }
  for (const auto& [message, sender] : u.tf_poses) {
    auto pose = ros2::fromRosPose(message, limits);
    if (!pose) {
      refuse(id, "pose", pose.error());
      continue;
    }
    // A pose is the UAV's only if it comes from the participant that registered the UAV
    // (on rt/tf anyone may write uav<k>/base_link; the mission checks the state's sender too).
    if (u.hello_sent && sender != u.sender) {
      refuse(id, "pose",
             protocol::makeError("sender",
                                 "not the participant that registered UAV " + std::to_string(id)));
      continue;
    }
    const int64_t stamp = ros2::fromRosTime(message.header.stamp);
    u.pose_history.emplace_back(stamp, *pose);
    while (u.pose_history.size() > kPoseHistory) u.pose_history.pop_front();
    u.have_pose = true;
    u.last_pose_wall = now;
    sendState(sender);
  }
  u.tf_poses.clear();

  auto statuses = u.statuses.take(16);
  any = any || !statuses.empty();
  for (size_t i = 0; i < statuses.messages.size(); ++i) {
    auto report = ros2::fromRosStatus(statuses.messages[i], limits);
    if (!report) {
      refuse(id, "status", report.error());
      continue;
    }
    u.report = *report;
    u.last_pose_wall = now;  // a status is a sign of life too
    sendState(statuses.senders[i]);
  }

  auto images = u.images.take(8);
  any = any || !images.empty();
  for (size_t i = 0; i < images.messages.size(); ++i) {
    if (u.pending.size() == kPendingImages) {
      refuse(id, "image", protocol::makeError("header.stamp", "no pose with this stamp came"));
      u.pending.pop_front();
    }
    u.pending.push_back({std::move(images.messages[i]), images.senders[i], now});
  }
  forwardFrames(id);

  if (u.hello_sent && !u.gone && u.have_pose &&
      now - u.last_pose_wall > std::chrono::duration<double>(config_.lost_after_s)) {
    spdlog::warn("ROS 2 UAV {}: no pose or status for {:.1f} s", id, config_.lost_after_s);
    mission_->onUavGone(id);
    u.gone = true;
  }
  return any;
}

void Ros2Bridge::forwardFrames(uint32_t id) {
  UavInput& u = *ep_->uavs[id];
  const protocol::ValidationLimits& limits = ep_->participant->config().limits;
  const auto now = Clock::now();
  while (!u.pending.empty()) {
    UavInput::Pending& p = u.pending.front();
    const int64_t stamp = ros2::fromRosTime(p.image.header.stamp);
    const protocol::Pose* pose = nullptr;
    for (auto it = u.pose_history.rbegin(); it != u.pose_history.rend(); ++it) {
      if (std::abs(it->first - stamp) <= kStampMatchNs) {
        pose = &it->second;
        break;
      }
    }
    if (!pose) {
      if (now - p.arrived < std::chrono::duration<double>(config_.pose_match_s)) return;
      refuse(id, "image", protocol::makeError("header.stamp", "no pose with this stamp came"));
      u.pending.pop_front();
      continue;
    }
    if (!u.hello_sent) {
      refuse(id, "image", protocol::makeError("uav_id", "no camera_info received yet"));
      u.pending.pop_front();
      continue;
    }
    // The same header check as a native frame, before the image is converted.
    protocol::FrameHeader h{
        id,      u.seq + 1, p.image.width, p.image.height, uint64_t{p.image.width} * p.image.height,
        p.sender};
    protocol::Status e = mission_->precheckFrame(h);
    if (!e) {
      auto depth = ros2::fromRosDepth(p.image, limits);
      if (!depth) {
        e = depth.error();
      } else {
        protocol::DepthFrame frame;
        frame.uav_id = id;
        frame.seq = ++u.seq;
        frame.stamp_ns = stamp;
        frame.T_W_B = *pose;
        frame.image = std::move(depth).value();
        // The mission counts and logs what it refuses itself.
        (void)mission_->onFrame(std::move(frame), p.sender);
      }
    }
    if (e) refuse(id, "image", *e);
    u.pending.pop_front();
  }
}

void Ros2Bridge::readLoop() {
  while (running_) {
    bool any = false;
    // rt/tf carries every UAV's frame: each map -> uav<k>/base_link goes to UAV k's poses.
    auto tfs = ep_->tf_in.take(16);
    for (size_t i = 0; i < tfs.messages.size(); ++i) {
      for (const auto& t : tfs.messages[i].transforms) {
        for (uint32_t id = 0; id < ep_->uavs.size(); ++id) {
          if (t.header.frame_id != ros2::kWorldFrame || t.child_frame_id != ros2::bodyFrame(id)) {
            continue;
          }
          ros2::PoseStamped p;
          p.header = t.header;
          p.pose.position = {t.transform.translation.x, t.transform.translation.y,
                             t.transform.translation.z};
          p.pose.orientation = t.transform.rotation;
          ep_->uavs[id]->tf_poses.emplace_back(std::move(p), tfs.senders[i]);
        }
      }
    }
    for (uint32_t id = 0; id < ep_->uavs.size(); ++id) any = readUav(id) || any;
    // Woken by whichever input comes first; the timeout bounds how late a lost UAV is seen.
    if (!any) ep_->inputs->wait(std::chrono::milliseconds(20));
  }
}

// The outputs on a thread of their own: a large mesh takes a while to extract and send, and
// the inputs (best effort, keep last 5) must not wait for it.
void Ros2Bridge::outputsLoop() {
  auto next_mesh = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(config_.mesh_period_s));
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.outputs_period_s));
  auto next = Clock::now();
  while (running_) {
    const auto now = Clock::now();
    if (now < next) {
      std::this_thread::sleep_for(
          std::min<Clock::duration>(next - now, std::chrono::milliseconds(20)));
      continue;
    }
    const bool mesh = now >= next_mesh;
    publishOutputs(mesh);
    next = now + period;
    if (mesh) {
      next_mesh = now + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(config_.mesh_period_s));
    }
  }
}

}  // namespace gs::server
