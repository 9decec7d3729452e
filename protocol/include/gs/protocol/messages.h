#pragma once
// Domain types of every message that crosses a process boundary (DDS or REST).
// Units: metres, radians, nanoseconds of sim time. Frames: world W is ENU (REP-103), body B
// is the UAV's FLU frame, camera C is the optical frame (z forward, x right, y down).

#include <Eigen/Geometry>
#include <cstdint>
#include <string_view>
#include <vector>

#include "gs/protocol/version.h"

namespace gs::protocol {

// Pose of a child frame in a parent frame, kept as translation + quaternion (not as an
// Isometry3d) so that it survives a wire round trip bit for bit.
struct Pose {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();

  Eigen::Isometry3d isometry() const;
  static Pose fromIsometry(const Eigen::Isometry3d& T);
  friend bool operator==(const Pose& a, const Pose& b);
};

// The mounting of a forward-looking camera: optical frame C (z forward, x right, y down) in
// the body frame B (x forward, y left, z up), offset by t_B_C [m, body frame]. Every UAV of a
// scenario carries its camera so (sim/frames.h).
Eigen::Isometry3d forwardCameraMount(const Eigen::Vector3d& t_B_C = Eigen::Vector3d::Zero());

struct CameraModel {
  uint32_t width = 0;
  uint32_t height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // pixels
  double min_range_m = 0.0;
  double max_range_m = 0.0;
  Pose T_B_C;  // camera optical frame in the body frame
  friend bool operator==(const CameraModel&, const CameraModel&) = default;
};

struct UavHello {
  uint32_t uav_id = 0;
  uint32_t protocol_version = kProtocolVersion;
  CameraModel camera;
  friend bool operator==(const UavHello&, const UavHello&) = default;
};

// Row-major uint16 depth in millimetres; 0 = no return within the camera's max range (the
// station may carve free space along the ray); a value below the camera's min range = a
// surface too near to measure (the station uses nothing of that ray).
struct DepthImage {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<uint16_t> depth_mm;

  uint16_t at(uint32_t u, uint32_t v) const { return depth_mm[size_t{v} * width + u]; }
  friend bool operator==(const DepthImage&, const DepthImage&) = default;
};

struct DepthFrame {
  uint32_t uav_id = 0;
  uint64_t seq = 0;  // strictly increasing per UAV
  int64_t stamp_ns = 0;
  Pose T_W_B;
  DepthImage image;
  friend bool operator==(const DepthFrame&, const DepthFrame&) = default;
};

enum class UavStatus : uint8_t { kIdle = 0, kFlying, kCapturing, kDone, kLost };
inline constexpr int kUavStatusCount = 5;

struct UavState {
  uint32_t uav_id = 0;
  int64_t stamp_ns = 0;
  Pose T_W_B;
  Eigen::Vector3d velocity_W = Eigen::Vector3d::Zero();
  UavStatus status = UavStatus::kIdle;
  uint64_t plan_id = 0;  // 0 = no plan received yet
  uint32_t waypoint_index = 0;
  double distance_flown_m = 0.0;
  friend bool operator==(const UavState&, const UavState&) = default;
};

struct Waypoint {
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  bool capture = false;  // take a depth frame on arrival
  // [s] hover this long on arrival, after sensing for a capture: the station's wait that keeps
  // UAVs apart in time (planner/deconfliction.h). 0 for most waypoints.
  double hold_s = 0.0;
  friend bool operator==(const Waypoint&, const Waypoint&) = default;
};

// The newest plan_id for a UAV replaces any older plan.
struct PathAssignment {
  uint32_t uav_id = 0;
  uint64_t plan_id = 0;
  std::vector<Waypoint> waypoints;
  friend bool operator==(const PathAssignment&, const PathAssignment&) = default;
};

enum class MissionPhase : uint8_t { kWaiting = 0, kRunning, kComplete, kAborted };
inline constexpr int kMissionPhaseCount = 4;

struct MissionState {
  MissionPhase phase = MissionPhase::kWaiting;
  int64_t sim_time_ns = 0;
  uint32_t ises_left = 0;
  uint64_t frames_integrated = 0;
  friend bool operator==(const MissionState&, const MissionState&) = default;
};

// Lockstep clock. The station publishes step k; each UAV simulates up to sim_time_ns,
// publishes its frames and state, then sends StepDone(k) naming its newest frame seq.
// The station issues k+1 only once every registered UAV acknowledged k and those frames
// arrived, so the run is independent of network timing.
// The plan a UAV must hold before simulating a step: plans and ticks travel on different
// topics, so the UAV waits for the plan named here rather than racing it.
struct PlanRef {
  uint32_t uav_id = 0;
  uint64_t plan_id = 0;
  // The station's acknowledgement (protocol v4): every frame of this UAV up to this sequence
  // number is journaled and survives a station crash; a UAV keeps the later ones and sends
  // them again to a restarted station.
  uint64_t frames_acked = 0;
  friend bool operator==(const PlanRef&, const PlanRef&) = default;
};
inline constexpr size_t kMaxPlanRefs = 256;  // matches the IDL bound

struct ClockTick {
  uint64_t step_id = 0;
  int64_t sim_time_ns = 0;  // end of this step
  int64_t step_ns = 0;      // length of this step
  int64_t hold_ns = 0;      // UAVs hover this long first (planning time charged to sim time)
  std::vector<PlanRef> plans;
  friend bool operator==(const ClockTick&, const ClockTick&) = default;
};

// Carries the UAV's end-of-step state so that state and acknowledgement arrive together.
struct StepDone {
  uint32_t uav_id = 0;
  uint64_t step_id = 0;
  uint64_t last_frame_seq = 0;  // 0 = no frame sent yet
  UavState state;
  friend bool operator==(const StepDone&, const StepDone&) = default;
};

std::string_view toString(UavStatus s);
std::string_view toString(MissionPhase p);

inline constexpr double nsToSeconds(int64_t ns) { return static_cast<double>(ns) * 1e-9; }
inline constexpr int64_t secondsToNs(double s) {
  return static_cast<int64_t>(s * 1e9 + (s >= 0.0 ? 0.5 : -0.5));
}

}  // namespace gs::protocol
