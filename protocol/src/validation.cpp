#include "gs/protocol/validation.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace gs::protocol {
namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

Status checkFinite(double v, const std::string& field) {
  if (!std::isfinite(v)) return makeError(field, "must be finite, got " + num(v));
  return std::nullopt;
}

Status checkStamp(int64_t ns, const std::string& field) {
  if (ns < 0) return makeError(field, "sim time must be >= 0, got " + std::to_string(ns));
  return std::nullopt;
}

}  // namespace

Status validateUavId(uint32_t uav_id, const ValidationLimits& limits, const char* field) {
  if (uav_id > limits.max_uav_id) {
    return makeError(field, "UAV id " + std::to_string(uav_id) + " outside 0.." +
                                std::to_string(limits.max_uav_id));
  }
  return std::nullopt;
}

Status validateProtocolVersion(uint32_t version, const char* field) {
  if (version != kProtocolVersion) {
    return makeError(field, "peer speaks protocol version " + std::to_string(version) +
                                ", this station speaks version " +
                                std::to_string(kProtocolVersion));
  }
  return std::nullopt;
}

Status validatePosition(const Eigen::Vector3d& p, const std::string& field,
                        const ValidationLimits& limits) {
  static const char* kAxes[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    const std::string f = field + "." + kAxes[i];
    if (auto e = checkFinite(p[i], f)) return e;
    if (std::abs(p[i]) > limits.coordinate_bound_m) {
      return makeError(f, num(p[i]) + " m outside +-" + num(limits.coordinate_bound_m) + " m");
    }
  }
  return std::nullopt;
}

Status validatePose(const Pose& pose, const std::string& field, const ValidationLimits& limits) {
  if (auto e = validatePosition(pose.translation, field + ".translation", limits)) return e;
  const Eigen::Vector4d& q = pose.rotation.coeffs();
  static const char* kParts[4] = {"x", "y", "z", "w"};
  for (int i = 0; i < 4; ++i) {
    if (auto e = checkFinite(q[i], field + ".rotation." + kParts[i])) return e;
  }
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > limits.quaternion_tolerance) {
    return makeError(field + ".rotation", "quaternion norm " + num(norm) + " not within " +
                                              num(limits.quaternion_tolerance) + " of 1");
  }
  return std::nullopt;
}

Status validateImageSize(uint64_t width, uint64_t height, const std::string& field,
                         const ValidationLimits& limits) {
  const std::string f = field.empty() ? "" : field + ".";
  if (width == 0 || width > limits.max_image_side) {
    return makeError(f + "width", "image width " + std::to_string(width) + " outside 1.." +
                                      std::to_string(limits.max_image_side));
  }
  if (height == 0 || height > limits.max_image_side) {
    return makeError(f + "height", "image height " + std::to_string(height) + " outside 1.." +
                                       std::to_string(limits.max_image_side));
  }
  if (width * height > limits.max_image_pixels) {
    return makeError(f + "width", "image " + std::to_string(width) + "x" + std::to_string(height) +
                                      " has more than " + std::to_string(limits.max_image_pixels) +
                                      " pixels");
  }
  return std::nullopt;
}

Status validateCamera(const CameraModel& c, const std::string& field,
                      const ValidationLimits& limits) {
  const std::string f = field.empty() ? "" : field + ".";
  if (auto e = validateImageSize(c.width, c.height, field, limits)) return e;
  const std::pair<double, const char*> focal[2] = {{c.fx, "fx"}, {c.fy, "fy"}};
  for (const auto& [v, name] : focal) {
    if (auto e = checkFinite(v, f + name)) return e;
    if (v <= 0.0) return makeError(f + name, "focal length must be > 0, got " + num(v));
  }
  if (auto e = checkFinite(c.cx, f + "cx")) return e;
  if (c.cx < 0.0 || c.cx >= c.width) {
    return makeError(
        f + "cx", "principal point " + num(c.cx) + " outside [0, " + std::to_string(c.width) + ")");
  }
  if (auto e = checkFinite(c.cy, f + "cy")) return e;
  if (c.cy < 0.0 || c.cy >= c.height) {
    return makeError(f + "cy", "principal point " + num(c.cy) + " outside [0, " +
                                   std::to_string(c.height) + ")");
  }
  if (auto e = checkFinite(c.min_range_m, f + "min_range")) return e;
  if (auto e = checkFinite(c.max_range_m, f + "max_range")) return e;
  if (c.min_range_m <= 0.0) {
    return makeError(f + "min_range", "must be > 0, got " + num(c.min_range_m));
  }
  if (c.max_range_m <= c.min_range_m) {
    return makeError(f + "max_range",
                     "must be > min_range " + num(c.min_range_m) + ", got " + num(c.max_range_m));
  }
  if (c.max_range_m > limits.max_range_m) {
    return makeError(f + "max_range",
                     num(c.max_range_m) + " m above the " + num(limits.max_range_m) + " m limit");
  }
  return validatePose(c.T_B_C, f + "T_B_C", limits);
}

Status validateDepthImage(const DepthImage& image, const std::string& field,
                          const ValidationLimits& limits) {
  const std::string f = field.empty() ? "" : field + ".";
  if (auto e = validateImageSize(image.width, image.height, field, limits)) return e;
  const size_t expected = size_t{image.width} * image.height;
  if (image.depth_mm.size() != expected) {
    return makeError(f + "depth_mm",
                     std::to_string(image.depth_mm.size()) +
                         " samples, expected width*height = " + std::to_string(expected));
  }
  return std::nullopt;
}

Status validate(const UavHello& m, const ValidationLimits& limits) {
  if (auto e = validateUavId(m.uav_id, limits)) return e;
  if (auto e = validateProtocolVersion(m.protocol_version)) return e;
  return validateCamera(m.camera, "camera", limits);
}

Status validate(const DepthFrame& m, const ValidationLimits& limits) {
  if (auto e = validateUavId(m.uav_id, limits)) return e;
  if (auto e = checkStamp(m.stamp_ns, "stamp_ns")) return e;
  if (auto e = validatePose(m.T_W_B, "T_W_B", limits)) return e;
  return validateDepthImage(m.image, "image", limits);
}

Status validate(const UavState& m, const ValidationLimits& limits) {
  if (auto e = validateUavId(m.uav_id, limits)) return e;
  if (auto e = checkStamp(m.stamp_ns, "stamp_ns")) return e;
  if (auto e = validatePose(m.T_W_B, "T_W_B", limits)) return e;
  static const char* kAxes[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    const std::string f = std::string("velocity_W.") + kAxes[i];
    if (auto e = checkFinite(m.velocity_W[i], f)) return e;
    if (std::abs(m.velocity_W[i]) > limits.max_speed_mps) {
      return makeError(
          f, num(m.velocity_W[i]) + " m/s outside +-" + num(limits.max_speed_mps) + " m/s");
    }
  }
  const int status = static_cast<int>(m.status);
  if (status < 0 || status >= kUavStatusCount) {
    return makeError("status", "unknown UAV status " + std::to_string(status));
  }
  if (auto e = checkFinite(m.distance_flown_m, "distance_flown_m")) return e;
  if (m.distance_flown_m < 0.0 || m.distance_flown_m > limits.max_distance_flown_m) {
    return makeError("distance_flown_m", num(m.distance_flown_m) + " m outside [0, " +
                                             num(limits.max_distance_flown_m) + "]");
  }
  return std::nullopt;
}

Status validate(const PathAssignment& m, const ValidationLimits& limits) {
  if (auto e = validateUavId(m.uav_id, limits)) return e;
  if (m.waypoints.size() > limits.max_waypoints) {
    return makeError("waypoints", std::to_string(m.waypoints.size()) + " waypoints, at most " +
                                      std::to_string(limits.max_waypoints) + " allowed");
  }
  for (size_t i = 0; i < m.waypoints.size(); ++i) {
    const std::string f = "waypoints[" + std::to_string(i) + "]";
    if (auto e = validatePosition(m.waypoints[i].position_W, f, limits)) return e;
    if (auto e = checkFinite(m.waypoints[i].yaw_rad, f + ".yaw")) return e;
    const double hold = m.waypoints[i].hold_s;
    if (!(hold >= 0.0 && hold <= limits.max_hold_s)) {
      return makeError(f + ".hold_s", "hold of " + std::to_string(hold) +
                                          " s, must be finite and in [0, " +
                                          std::to_string(limits.max_hold_s) + "]");
    }
  }
  return std::nullopt;
}

Status validate(const MissionState& m, const ValidationLimits&) {
  const int phase = static_cast<int>(m.phase);
  if (phase < 0 || phase >= kMissionPhaseCount) {
    return makeError("phase", "unknown mission phase " + std::to_string(phase));
  }
  return checkStamp(m.sim_time_ns, "sim_time_ns");
}

Status validate(const ClockTick& m, const ValidationLimits& limits) {
  if (auto e = checkStamp(m.sim_time_ns, "sim_time_ns")) return e;
  if (m.step_ns <= 0) {
    return makeError("step_ns", "step length must be > 0, got " + std::to_string(m.step_ns));
  }
  if (m.hold_ns < 0) {
    return makeError("hold_ns", "hold must be >= 0, got " + std::to_string(m.hold_ns));
  }
  if (m.plans.size() > kMaxPlanRefs) {
    return makeError("plans", std::to_string(m.plans.size()) + " entries, at most " +
                                  std::to_string(kMaxPlanRefs) + " allowed");
  }
  for (size_t i = 0; i < m.plans.size(); ++i) {
    const std::string f = "plans[" + std::to_string(i) + "].uav_id";
    if (auto e = validateUavId(m.plans[i].uav_id, limits, f.c_str())) return e;
  }
  return std::nullopt;
}

Status validate(const StepDone& m, const ValidationLimits& limits) {
  if (auto e = validateUavId(m.uav_id, limits)) return e;
  if (m.state.uav_id != m.uav_id) {
    return makeError("state.uav_id", "state of UAV " + std::to_string(m.state.uav_id) +
                                         " in the step ack of UAV " + std::to_string(m.uav_id));
  }
  if (auto e = validate(m.state, limits)) return makeError("state." + e->field, e->reason);
  return std::nullopt;
}

Status validateFrameMatchesCamera(const DepthFrame& frame, const CameraModel& camera) {
  if (frame.image.width != camera.width) {
    return makeError("image.width", "frame width " + std::to_string(frame.image.width) +
                                        " differs from the registered camera's " +
                                        std::to_string(camera.width));
  }
  if (frame.image.height != camera.height) {
    return makeError("image.height", "frame height " + std::to_string(frame.image.height) +
                                         " differs from the registered camera's " +
                                         std::to_string(camera.height));
  }
  return std::nullopt;
}

Status SequenceTracker::accept(uint32_t uav_id, uint64_t seq, const char* field) {
  auto it = last_.find(uav_id);
  if (it != last_.end() && seq <= it->second) {
    return makeError(field, "sequence number " + std::to_string(seq) + " from UAV " +
                                std::to_string(uav_id) + " not greater than the last one, " +
                                std::to_string(it->second));
  }
  const uint64_t last = it == last_.end() ? 0 : it->second;
  if (seq - last > max_jump_) {
    return makeError(field, "sequence number " + std::to_string(seq) + " from UAV " +
                                std::to_string(uav_id) + " jumps " + std::to_string(seq - last) +
                                " past the last one, " + std::to_string(last) + " (at most " +
                                std::to_string(max_jump_) + ")");
  }
  last_[uav_id] = seq;
  return std::nullopt;
}

uint64_t SequenceTracker::last(uint32_t uav_id) const {
  auto it = last_.find(uav_id);
  return it == last_.end() ? 0 : it->second;
}

}  // namespace gs::protocol
