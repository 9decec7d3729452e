#pragma once
// Ros2Bridge: gsd on the ROS 2 wire (gsd --ros2, issue 24). ROS 2 UAVs and tools talk to the
// station over plain DDS with ROS 2's topic names, types and QoS (gs/protocol/ros2/), with no
// bridge process and no ROS 2 build dependency. It is the mission's FleetLink: everything the
// mission sends goes to the native link (native UAVs keep working alongside) and to ROS 2.
//
// Per UAV k in 0..uavs-1, under the namespace prefix P ("" or e.g. "site1/"):
//   reads   P uav<k>/camera/depth/image_rect_raw  sensor_msgs/Image (16UC1 mm or 32FC1 m)
//           P uav<k>/camera/depth/camera_info     sensor_msgs/CameraInfo
//           P uav<k>/pose                         geometry_msgs/PoseStamped (map, ENU)
//           tf: map -> uav<k>/base_link            the same pose, from the UAV's participant
//           P uav<k>/status                       std_msgs/String (ros2/convert.h)
//   writes  P uav<k>/plan                         nav_msgs/Path (latched)
// and for everyone: P clock (rosgraph_msgs/Clock, the station's sim time at every tick),
// tf (map -> uav<k>/base_link), P gs/ises (Marker POINTS), P gs/mesh (MarkerArray of
// TRIANGLE_LIST chunks), P gs/mission_state (std_msgs/String, the REST status JSON).
//
// A ROS 2 UAV is registered by its first valid CameraInfo (the camera's ranges and mounting
// come from the scenario); its frames pair each image with the pose of the same stamp. Every
// input then goes through the Mission's own checks (identity, camera, sequence, values): a
// ROS 2 UAV gets no shortcut. ROS 2 UAVs fly in real time: use them with --free-running.

#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "gs/protocol/dds.h"
#include "gs/protocol/ros2/dds.h"
#include "gs/server/fleet_link.h"
#include "gs/server/mission.h"

namespace gs::server {

struct Ros2BridgeConfig {
  std::string ns;                       // topic prefix without "rt/", "" or ending in '/'
  uint32_t uavs = 1;                    // ROS 2 UAVs listened for: uav0 .. uav<uavs-1>
  protocol::CameraModel mounting;       // ranges and T_B_C of every UAV's camera (the scenario's)
  double outputs_period_s = 0.5;        // [wall s] tf, ISEs, mission state
  double mesh_period_s = 5.0;           // [wall s] the mesh
  size_t mesh_chunk_triangles = 20000;  // per TRIANGLE_LIST marker (a DDS sample each)
  double lost_after_s = 3.0;            // [wall s] without a pose: the UAV is gone
  double pose_match_s = 1.0;  // [wall s] an image waits this long for its pose, then is dropped
};

class Ros2Bridge : public FleetLink {
 public:
  // `native` may be null (a ROS 2 only station); it must outlive the bridge.
  static protocol::Result<std::unique_ptr<Ros2Bridge>> create(
      std::shared_ptr<protocol::Participant> participant, Ros2BridgeConfig config, Mission* mission,
      FleetLink* native);
  ~Ros2Bridge() override;

  void start();
  void stop();

  protocol::Status sendPlan(const protocol::PathAssignment& plan) override;
  protocol::Status sendTick(const protocol::ClockTick& tick) override;
  protocol::Status sendMissionState(const protocol::MissionState& state) override;

 private:
  struct Endpoints;
  struct UavInput;
  Ros2Bridge(Ros2BridgeConfig config, Mission* mission, FleetLink* native,
             std::unique_ptr<Endpoints> endpoints);
  void readLoop();
  void outputsLoop();
  bool readUav(uint32_t id);  // true if anything arrived
  void forwardFrames(uint32_t id);
  void publishOutputs(bool with_mesh);
  void refuse(uint32_t id, const std::string& topic, const protocol::Error& error);

  Ros2BridgeConfig config_;
  Mission* mission_;
  FleetLink* native_;
  std::unique_ptr<Endpoints> ep_;
  std::mutex send_mutex_;  // plan stamps, sim time
  std::map<uint32_t, std::deque<std::pair<int64_t, uint64_t>>> plan_stamps_;  // stamp -> plan
  int64_t sim_time_ns_ = 0;
  std::thread thread_;          // inputs
  std::thread outputs_thread_;  // tf, ISEs, mesh, mission state
  std::atomic<bool> running_{false};
};

}  // namespace gs::server
