#pragma once
// What the native (uav_client.cpp) and the ROS 2 (uav_client_ros2.cpp) UAV loops share.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <vector>

#include "gs/protocol/messages.h"
#include "gs/sim/depth_camera.h"
#include "gs/sim/frames.h"
#include "gs/sim/kinematics.h"
#include "gs/sim/raycast_scene.h"
#include "gs/sim/scenes.h"
#include "gs/sim/uav_client.h"

namespace gs::sim::detail {

// The scene this UAV's camera sees, or nothing after logging why (the UAV then exits 2).
std::optional<RaycastScene> loadRaycastScene(const UavClientConfig& config);

inline protocol::CameraModel cameraModel(const DepthCameraConfig& c,
                                         const Eigen::Isometry3d& T_B_C) {
  protocol::CameraModel m;
  m.width = static_cast<uint32_t>(c.width);
  m.height = static_cast<uint32_t>(c.height);
  m.fx = c.fx;
  m.fy = c.fy;
  m.cx = c.cx;
  m.cy = c.cy;
  m.min_range_m = c.min_range;
  m.max_range_m = c.max_range;
  m.T_B_C = protocol::Pose::fromIsometry(T_B_C);
  return m;
}

// Seed of one capture's noise: distinct per UAV and capture, fixed by the run's seed.
inline uint64_t captureSeed(uint64_t seed, uint32_t uav, uint64_t seq) {
  uint64_t h = seed * 0x9E3779B97F4A7C15ULL;
  h ^= (uint64_t{uav} + 1) * 0xC2B2AE3D27D4EB4FULL;
  h ^= seq * 0x165667B19E3779F9ULL;
  return h ^ (h >> 29);
}

inline std::vector<Waypoint> yawSweep(const UavPose& start, int captures) {
  std::vector<Waypoint> path;
  for (int i = 0; i < captures; ++i) {
    const double yaw = start.yaw + 2.0 * std::numbers::pi * i / captures;
    path.push_back({start.position, std::remainder(yaw, 2.0 * std::numbers::pi), true});
  }
  return path;
}

}  // namespace gs::sim::detail
