#pragma once
// Frames (REP-103): world W is ENU (z up); body B is x forward, y left, z up; a 4-DoF UAV
// only yaws about z. The camera optical frame C has z forward, x right, y down and is
// mounted horizontally, looking along body x.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gs/protocol/messages.h"

namespace gs::sim {

struct UavPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, world
  double yaw = 0.0;                                    // rad about world z, 0 = facing +x
};

inline Eigen::Isometry3d T_W_B(const UavPose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(pose.position);
  T.rotate(Eigen::AngleAxisd(pose.yaw, Eigen::Vector3d::UnitZ()));
  return T;
}

// Body -> optical rotation of a forward-looking camera, offset by `t_B_C` (m, body frame).
inline Eigen::Isometry3d T_B_C_forward(const Eigen::Vector3d& t_B_C = Eigen::Vector3d::Zero()) {
  return protocol::forwardCameraMount(t_B_C);
}

inline Eigen::Isometry3d T_W_C(const UavPose& pose,
                               const Eigen::Isometry3d& T_B_C = T_B_C_forward()) {
  return T_W_B(pose) * T_B_C;
}

}  // namespace gs::sim
