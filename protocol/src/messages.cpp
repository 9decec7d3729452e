#include "gs/protocol/messages.h"

namespace gs::protocol {

Eigen::Isometry3d forwardCameraMount(const Eigen::Vector3d& t_B_C) {
  Eigen::Matrix3d R_B_C;
  // Columns are the optical axes in body coordinates: x_C = -y_B, y_C = -z_B, z_C = x_B.
  R_B_C << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_B_C;
  T.translation() = t_B_C;
  return T;
}

Eigen::Isometry3d Pose::isometry() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation.normalized().toRotationMatrix();
  T.translation() = translation;
  return T;
}

Pose Pose::fromIsometry(const Eigen::Isometry3d& T) {
  Pose p;
  p.translation = T.translation();
  p.rotation = Eigen::Quaterniond(T.rotation()).normalized();
  return p;
}

bool operator==(const Pose& a, const Pose& b) {
  return a.translation == b.translation && a.rotation.coeffs() == b.rotation.coeffs();
}

std::string_view toString(UavStatus s) {
  switch (s) {
    case UavStatus::kIdle:
      return "idle";
    case UavStatus::kFlying:
      return "flying";
    case UavStatus::kCapturing:
      return "capturing";
    case UavStatus::kDone:
      return "done";
    case UavStatus::kLost:
      return "lost";
  }
  return "unknown";
}

std::string_view toString(MissionPhase p) {
  switch (p) {
    case MissionPhase::kWaiting:
      return "waiting";
    case MissionPhase::kRunning:
      return "running";
    case MissionPhase::kComplete:
      return "complete";
    case MissionPhase::kAborted:
      return "aborted";
  }
  return "unknown";
}

}  // namespace gs::protocol
