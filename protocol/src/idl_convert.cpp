#include "idl_convert.h"

#include <cstdint>
#include <cstring>
#include <string>

namespace gs::protocol::idl {
namespace {

// The value an IDL enum field holds, read as the 32-bit integer it is on the wire. Loading the
// field as its C enum type would be undefined behaviour for a value outside the enumerators'
// range (a C++ enum without a fixed type only holds the values of its smallest bit-field; UBSan
// reports it), and that is exactly the value decode() must be able to refuse.
template <typename Enum>
int64_t rawEnum(const Enum& e) {
  static_assert(sizeof(Enum) == sizeof(int32_t), "IDL enums travel as 32-bit integers");
  int32_t v = 0;
  std::memcpy(&v, &e, sizeof v);
  return v;
}

gs_idl_Vec3 toVec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d fromVec(const gs_idl_Vec3& v) { return {v.x, v.y, v.z}; }

gs_idl_Pose toPose(const Pose& p) {
  gs_idl_Pose out{};
  out.position = toVec(p.translation);
  const Eigen::Quaterniond& q = p.rotation;
  out.orientation = {q.x(), q.y(), q.z(), q.w()};
  return out;
}

Pose fromPose(const gs_idl_Pose& p) {
  Pose out;
  out.translation = fromVec(p.position);
  // Eigen's constructor order is (w, x, y, z).
  out.rotation =
      Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
  return out;
}

gs_idl_CameraModel toCamera(const CameraModel& c) {
  gs_idl_CameraModel out{};
  out.width = c.width;
  out.height = c.height;
  out.fx = c.fx;
  out.fy = c.fy;
  out.cx = c.cx;
  out.cy = c.cy;
  out.min_range = c.min_range_m;
  out.max_range = c.max_range_m;
  out.T_B_C = toPose(c.T_B_C);
  return out;
}

CameraModel fromCamera(const gs_idl_CameraModel& c) {
  CameraModel out;
  out.width = c.width;
  out.height = c.height;
  out.fx = c.fx;
  out.fy = c.fy;
  out.cx = c.cx;
  out.cy = c.cy;
  out.min_range_m = c.min_range;
  out.max_range_m = c.max_range;
  out.T_B_C = fromPose(c.T_B_C);
  return out;
}

}  // namespace

void encode(const UavHello& m, Encoded<UavHello>& out) {
  out.sample.uav_id = m.uav_id;
  out.sample.protocol_version = m.protocol_version;
  out.sample.camera = toCamera(m.camera);
}

void encode(const DepthFrame& m, Encoded<DepthFrame>& out) {
  gs_idl_DepthFrame& s = out.sample;
  s.uav_id = m.uav_id;
  s.seq = m.seq;
  s.stamp_ns = m.stamp_ns;
  s.T_W_B = toPose(m.T_W_B);
  s.width = m.image.width;
  s.height = m.image.height;
  // Borrowed: the writer serializes synchronously, so no copy of ~650 kB per frame.
  s.depth_mm._length = static_cast<uint32_t>(m.image.depth_mm.size());
  s.depth_mm._maximum = s.depth_mm._length;
  s.depth_mm._buffer = const_cast<uint16_t*>(m.image.depth_mm.data());
  s.depth_mm._release = false;
}

void encode(const UavState& m, Encoded<UavState>& out) {
  gs_idl_UavState& s = out.sample;
  s.uav_id = m.uav_id;
  s.stamp_ns = m.stamp_ns;
  s.T_W_B = toPose(m.T_W_B);
  s.velocity_W = toVec(m.velocity_W);
  s.status = static_cast<gs_idl_UavStatus>(m.status);
  s.plan_id = m.plan_id;
  s.waypoint_index = m.waypoint_index;
  s.distance_flown = m.distance_flown_m;
}

void encode(const PathAssignment& m, Encoded<PathAssignment>& out) {
  out.waypoints.clear();
  out.waypoints.reserve(m.waypoints.size());
  for (const Waypoint& w : m.waypoints) {
    out.waypoints.push_back(
        {w.position_W.x(), w.position_W.y(), w.position_W.z(), w.yaw_rad, w.capture, w.hold_s});
  }
  gs_idl_PathAssignment& s = out.sample;
  s.uav_id = m.uav_id;
  s.plan_id = m.plan_id;
  s.waypoints._length = static_cast<uint32_t>(out.waypoints.size());
  s.waypoints._maximum = s.waypoints._length;
  s.waypoints._buffer = out.waypoints.data();
  s.waypoints._release = false;
}

void encode(const MissionState& m, Encoded<MissionState>& out) {
  out.sample.phase = static_cast<gs_idl_MissionPhase>(m.phase);
  out.sample.sim_time_ns = m.sim_time_ns;
  out.sample.ises_left = m.ises_left;
  out.sample.frames_integrated = m.frames_integrated;
}

void encode(const ClockTick& m, Encoded<ClockTick>& out) {
  out.sample.step_id = m.step_id;
  out.sample.sim_time_ns = m.sim_time_ns;
  out.sample.step_ns = m.step_ns;
  out.sample.hold_ns = m.hold_ns;
  out.plans.clear();
  for (const PlanRef& p : m.plans) out.plans.push_back({p.uav_id, p.plan_id, p.frames_acked});
  out.sample.plans._length = static_cast<uint32_t>(out.plans.size());
  out.sample.plans._maximum = out.sample.plans._length;
  out.sample.plans._buffer = out.plans.data();
  out.sample.plans._release = false;
}

void encode(const StepDone& m, Encoded<StepDone>& out) {
  out.sample.uav_id = m.uav_id;
  out.sample.step_id = m.step_id;
  out.sample.last_frame_seq = m.last_frame_seq;
  Encoded<UavState> state;
  encode(m.state, state);
  out.sample.state = state.sample;
}

Result<UavHello> decode(const gs_idl_UavHello& s) {
  UavHello m;
  m.uav_id = s.uav_id;
  m.protocol_version = s.protocol_version;
  m.camera = fromCamera(s.camera);
  return m;
}

Result<DepthFrame> decode(const gs_idl_DepthFrame& s) {
  DepthFrame m;
  m.uav_id = s.uav_id;
  m.seq = s.seq;
  m.stamp_ns = s.stamp_ns;
  m.T_W_B = fromPose(s.T_W_B);
  m.image.width = s.width;
  m.image.height = s.height;
  if (s.depth_mm._length > 0 && s.depth_mm._buffer == nullptr) {
    return makeError("image.depth_mm", "sequence has a length but no buffer");
  }
  m.image.depth_mm.assign(s.depth_mm._buffer, s.depth_mm._buffer + s.depth_mm._length);
  return m;
}

Result<UavState> decode(const gs_idl_UavState& s) {
  const int64_t status = rawEnum(s.status);
  if (status < 0 || status >= kUavStatusCount) {
    return makeError("status", "unknown UAV status " + std::to_string(status));
  }
  UavState m;
  m.uav_id = s.uav_id;
  m.stamp_ns = s.stamp_ns;
  m.T_W_B = fromPose(s.T_W_B);
  m.velocity_W = fromVec(s.velocity_W);
  m.status = static_cast<UavStatus>(status);
  m.plan_id = s.plan_id;
  m.waypoint_index = s.waypoint_index;
  m.distance_flown_m = s.distance_flown;
  return m;
}

Result<PathAssignment> decode(const gs_idl_PathAssignment& s) {
  if (s.waypoints._length > 0 && s.waypoints._buffer == nullptr) {
    return makeError("waypoints", "sequence has a length but no buffer");
  }
  PathAssignment m;
  m.uav_id = s.uav_id;
  m.plan_id = s.plan_id;
  m.waypoints.reserve(s.waypoints._length);
  for (uint32_t i = 0; i < s.waypoints._length; ++i) {
    const gs_idl_Waypoint& w = s.waypoints._buffer[i];
    m.waypoints.push_back({Eigen::Vector3d(w.x, w.y, w.z), w.yaw, w.capture, w.hold_s});
  }
  return m;
}

Result<MissionState> decode(const gs_idl_MissionState& s) {
  const int64_t phase = rawEnum(s.phase);
  if (phase < 0 || phase >= kMissionPhaseCount) {
    return makeError("phase", "unknown mission phase " + std::to_string(phase));
  }
  MissionState m;
  m.phase = static_cast<MissionPhase>(phase);
  m.sim_time_ns = s.sim_time_ns;
  m.ises_left = s.ises_left;
  m.frames_integrated = s.frames_integrated;
  return m;
}

Result<ClockTick> decode(const gs_idl_ClockTick& s) {
  if (s.plans._length > 0 && s.plans._buffer == nullptr) {
    return makeError("plans", "sequence has a length but no buffer");
  }
  ClockTick m{s.step_id, s.sim_time_ns, s.step_ns, s.hold_ns, {}};
  for (uint32_t i = 0; i < s.plans._length; ++i) {
    m.plans.push_back(
        {s.plans._buffer[i].uav_id, s.plans._buffer[i].plan_id, s.plans._buffer[i].frames_acked});
  }
  return m;
}

Result<StepDone> decode(const gs_idl_StepDone& s) {
  auto state = decode(s.state);
  if (!state.ok()) return makeError("state." + state.error().field, state.error().reason);
  return StepDone{s.uav_id, s.step_id, s.last_frame_seq, std::move(state).value()};
}

}  // namespace gs::protocol::idl
