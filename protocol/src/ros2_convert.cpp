// gs/protocol/ros2/convert.h: the station's messages <-> ROS 2 messages.

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "gs/protocol/ros2/convert.h"

namespace gs::protocol::ros2 {
namespace {

constexpr int64_t kNsPerSecond = 1000000000;

Quaternion toRos(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }
Eigen::Quaterniond fromRos(const Quaternion& q) { return {q.w, q.x, q.y, q.z}; }

Quaternion yawQuaternion(double yaw) {
  return {0.0, 0.0, std::sin(0.5 * yaw), std::cos(0.5 * yaw)};
}

Status checkTime(const Time& t, const std::string& field) {
  if (t.nanosec >= kNsPerSecond) {
    return makeError(field + ".nanosec", std::to_string(t.nanosec) + " is not below 1e9");
  }
  if (t.sec < 0) return makeError(field + ".sec", "negative (" + std::to_string(t.sec) + ")");
  return std::nullopt;
}

Status checkFrame(const std::string& frame_id, const std::string& field) {
  if (frame_id != kWorldFrame) {
    return makeError(field, "frame '" + frame_id.substr(0, 64) + "', expected '" + kWorldFrame +
                                "' (the station's world frame)");
  }
  return std::nullopt;
}

}  // namespace

std::string bodyFrame(uint32_t uav_id) { return "uav" + std::to_string(uav_id) + "/base_link"; }
std::string cameraFrame(uint32_t uav_id) { return "uav" + std::to_string(uav_id) + "/camera"; }

Time toRosTime(int64_t ns) {
  if (ns <= 0) return {};
  const int64_t sec = ns / kNsPerSecond;
  if (sec > std::numeric_limits<int32_t>::max()) {
    return {std::numeric_limits<int32_t>::max(), static_cast<uint32_t>(kNsPerSecond - 1)};
  }
  return {static_cast<int32_t>(sec), static_cast<uint32_t>(ns % kNsPerSecond)};
}

int64_t fromRosTime(const Time& t) { return int64_t{t.sec} * kNsPerSecond + t.nanosec; }

// ---------------------------------------------------------------- station -> ROS 2

Path toRosPath(const PathAssignment& plan, int64_t stamp_ns) {
  Path path;
  path.header = {toRosTime(stamp_ns), kWorldFrame};
  path.poses.reserve(plan.waypoints.size());
  for (const Waypoint& w : plan.waypoints) {
    PoseStamped p;
    p.header.frame_id = w.capture ? kCaptureFrame : kWorldFrame;
    p.header.stamp = toRosTime(secondsToNs(w.hold_s));
    p.pose.position = {w.position_W.x(), w.position_W.y(), w.position_W.z()};
    p.pose.orientation = yawQuaternion(w.yaw_rad);
    path.poses.push_back(std::move(p));
  }
  return path;
}

PoseStamped toRosPose(const protocol::Pose& T_W_B, int64_t stamp_ns) {
  PoseStamped p;
  p.header = {toRosTime(stamp_ns), kWorldFrame};
  p.pose.position = {T_W_B.translation.x(), T_W_B.translation.y(), T_W_B.translation.z()};
  p.pose.orientation = toRos(T_W_B.rotation);
  return p;
}

TransformStamped toRosTransform(uint32_t uav_id, const protocol::Pose& T_W_B, int64_t stamp_ns) {
  TransformStamped t;
  t.header = {toRosTime(stamp_ns), kWorldFrame};
  t.child_frame_id = bodyFrame(uav_id);
  t.transform.translation = {T_W_B.translation.x(), T_W_B.translation.y(), T_W_B.translation.z()};
  t.transform.rotation = toRos(T_W_B.rotation);
  return t;
}

Image toRosDepth(uint32_t uav_id, const DepthImage& image, int64_t stamp_ns) {
  Image out;
  out.header = {toRosTime(stamp_ns), cameraFrame(uav_id)};
  out.width = image.width;
  out.height = image.height;
  out.encoding = "16UC1";
  out.is_bigendian = 0;
  out.step = image.width * 2;
  out.data.resize(image.depth_mm.size() * 2);
  for (size_t i = 0; i < image.depth_mm.size(); ++i) {
    out.data[2 * i] = static_cast<uint8_t>(image.depth_mm[i] & 0xff);
    out.data[2 * i + 1] = static_cast<uint8_t>(image.depth_mm[i] >> 8);
  }
  return out;
}

CameraInfo toRosCameraInfo(uint32_t uav_id, const CameraModel& camera, int64_t stamp_ns) {
  CameraInfo info;
  info.header = {toRosTime(stamp_ns), cameraFrame(uav_id)};
  info.width = camera.width;
  info.height = camera.height;
  info.distortion_model = "plumb_bob";
  info.d = {0, 0, 0, 0, 0};
  info.k = {camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1};
  info.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.p = {camera.fx, 0, camera.cx, 0, 0, camera.fy, camera.cy, 0, 0, 0, 1, 0};
  return info;
}

// ---------------------------------------------------------------- ROS 2 -> station

Result<PathAssignment> fromRosPath(const Path& path, uint32_t uav_id, uint64_t plan_id,
                                   const ValidationLimits& limits) {
  if (auto e = checkFrame(path.header.frame_id, "header.frame_id")) return *e;
  if (auto e = checkTime(path.header.stamp, "header.stamp")) return *e;
  if (path.poses.size() > limits.max_waypoints) {
    return makeError("poses", std::to_string(path.poses.size()) + " poses, at most " +
                                  std::to_string(limits.max_waypoints));
  }
  PathAssignment plan;
  plan.uav_id = uav_id;
  plan.plan_id = plan_id;
  plan.waypoints.reserve(path.poses.size());
  for (size_t i = 0; i < path.poses.size(); ++i) {
    const PoseStamped& p = path.poses[i];
    const std::string field = "poses[" + std::to_string(i) + "]";
    const bool capture = p.header.frame_id == kCaptureFrame;
    if (!capture && p.header.frame_id != kWorldFrame) {
      return makeError(field + ".header.frame_id", "'" + p.header.frame_id.substr(0, 64) +
                                                       "', expected '" + kWorldFrame + "' or '" +
                                                       kCaptureFrame + "'");
    }
    if (auto e = checkTime(p.header.stamp, field + ".header.stamp")) return *e;
    const Quaternion& q = p.pose.orientation;
    for (double v : {q.x, q.y, q.z, q.w}) {
      if (!std::isfinite(v)) return makeError(field + ".pose.orientation", "not finite");
    }
    Waypoint w;
    w.position_W = {p.pose.position.x, p.pose.position.y, p.pose.position.z};
    w.yaw_rad = std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
    w.capture = capture;
    w.hold_s = nsToSeconds(fromRosTime(p.header.stamp));
    plan.waypoints.push_back(w);
  }
  if (auto e = validate(plan, limits)) return *e;
  return plan;
}

Result<protocol::Pose> fromRosPose(const PoseStamped& pose, const ValidationLimits& limits) {
  if (auto e = checkFrame(pose.header.frame_id, "header.frame_id")) return *e;
  if (auto e = checkTime(pose.header.stamp, "header.stamp")) return *e;
  protocol::Pose out;
  out.translation = {pose.pose.position.x, pose.pose.position.y, pose.pose.position.z};
  out.rotation = fromRos(pose.pose.orientation);
  if (auto e = validatePose(out, "pose", limits)) return *e;
  return out;
}

Result<DepthImage> fromRosDepth(const Image& image, const ValidationLimits& limits) {
  if (auto e = validateImageSize(image.width, image.height, "image", limits)) return *e;
  if (auto e = checkTime(image.header.stamp, "header.stamp")) return *e;
  const bool mm16 = image.encoding == "16UC1" || image.encoding == "mono16";
  const bool m32 = image.encoding == "32FC1";
  if (!mm16 && !m32) {
    return makeError("encoding",
                     "'" + image.encoding.substr(0, 32) + "', expected 16UC1 (mm) or 32FC1 (m)");
  }
  if (image.is_bigendian > 1) return makeError("is_bigendian", "must be 0 or 1");
  const uint64_t bytes_per_pixel = mm16 ? 2 : 4;
  const uint64_t row = uint64_t{image.width} * bytes_per_pixel;
  if (image.step < row) {
    return makeError("step", std::to_string(image.step) + " bytes, a row of " +
                                 std::to_string(image.width) + " pixels needs " +
                                 std::to_string(row));
  }
  if (image.data.size() != uint64_t{image.step} * image.height) {
    return makeError("data", std::to_string(image.data.size()) +
                                 " bytes, expected step * height = " +
                                 std::to_string(uint64_t{image.step} * image.height));
  }
  const bool big = image.is_bigendian == 1;
  DepthImage out;
  out.width = image.width;
  out.height = image.height;
  out.depth_mm.resize(size_t{image.width} * image.height);
  for (uint32_t v = 0; v < image.height; ++v) {
    const uint8_t* r = image.data.data() + size_t{v} * image.step;
    uint16_t* o = out.depth_mm.data() + size_t{v} * image.width;
    for (uint32_t u = 0; u < image.width; ++u) {
      if (mm16) {
        const uint8_t* b = r + 2 * u;
        o[u] =
            big ? static_cast<uint16_t>(b[0] << 8 | b[1]) : static_cast<uint16_t>(b[1] << 8 | b[0]);
        continue;
      }
      const uint8_t* b = r + 4 * u;
      const uint32_t bits =
          big ? (uint32_t{b[0]} << 24 | uint32_t{b[1]} << 16 | uint32_t{b[2]} << 8 | b[3])
              : (uint32_t{b[3]} << 24 | uint32_t{b[2]} << 16 | uint32_t{b[1]} << 8 | b[0]);
      const float m = std::bit_cast<float>(bits);
      if (std::isinf(m) && m > 0) {
        o[u] = 0;  // no return
      } else if (!(m > 0.0f)) {
        o[u] = 1;  // NaN, -Inf, <= 0: unusable, below every min range
      } else {
        const double mm = std::round(static_cast<double>(m) * 1000.0);
        o[u] = mm > 65535.0 ? 0 : static_cast<uint16_t>(std::max(1.0, mm));
      }
    }
  }
  return out;
}

Result<CameraModel> fromRosCameraInfo(const CameraInfo& info, const CameraModel& mounting,
                                      const ValidationLimits& limits) {
  if (auto e = checkTime(info.header.stamp, "header.stamp")) return *e;
  for (size_t i = 0; i < info.d.size(); ++i) {
    if (info.d[i] != 0.0) {
      return makeError("d[" + std::to_string(i) + "]",
                       "non-zero distortion: the station needs a rectified depth image");
    }
  }
  if (info.k[1] != 0.0 || info.k[3] != 0.0 || info.k[6] != 0.0 || info.k[7] != 0.0 ||
      info.k[8] != 1.0) {
    return makeError("k", "not a pinhole matrix [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  if (info.binning_x > 1 || info.binning_y > 1)
    return makeError("binning_x", "binning is not supported");
  if (info.roi.width != 0 || info.roi.height != 0 || info.roi.x_offset != 0 ||
      info.roi.y_offset != 0) {
    return makeError("roi", "a region of interest is not supported");
  }
  CameraModel camera = mounting;
  camera.width = info.width;
  camera.height = info.height;
  camera.fx = info.k[0];
  camera.cx = info.k[2];
  camera.fy = info.k[4];
  camera.cy = info.k[5];
  if (auto e = validateCamera(camera, "camera_info", limits)) return *e;
  return camera;
}

String toRosStatus(const UavReport& report) {
  nlohmann::json j = {{"state", std::string(toString(report.status))},
                      {"plan_stamp_ns", report.plan_stamp_ns},
                      {"waypoint", report.waypoint_index},
                      {"distance_m", report.distance_flown_m}};
  return String{j.dump()};
}

Result<UavReport> fromRosStatus(const String& text, const ValidationLimits& limits) {
  if (text.data.size() > 1024) return makeError("status", "longer than 1 KiB");
  const nlohmann::json j = nlohmann::json::parse(text.data, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return makeError("status", "not a JSON object");
  UavReport r;
  const auto state = j.find("state");
  if (state == j.end() || !state->is_string()) return makeError("status.state", "missing");
  const std::string s = *state;
  bool known = false;
  for (UavStatus candidate :
       {UavStatus::kIdle, UavStatus::kFlying, UavStatus::kCapturing, UavStatus::kDone}) {
    if (s == toString(candidate)) {
      r.status = candidate;
      known = true;
    }
  }
  if (!known) {
    return makeError("status.state",
                     "'" + s.substr(0, 32) + "' is not idle, flying, capturing or done");
  }
  auto integer = [&](const char* key, auto& out) -> Status {
    const auto it = j.find(key);
    if (it == j.end()) return std::nullopt;  // optional, stays 0
    if (!it->is_number_integer() || it->template get<int64_t>() < 0) {
      return makeError(std::string("status.") + key, "must be an integer >= 0");
    }
    const auto v = it->template get<uint64_t>();
    if (v > static_cast<uint64_t>(std::numeric_limits<std::decay_t<decltype(out)>>::max())) {
      return makeError(std::string("status.") + key, "too large");
    }
    out = static_cast<std::decay_t<decltype(out)>>(v);
    return std::nullopt;
  };
  if (auto e = integer("plan_stamp_ns", r.plan_stamp_ns)) return *e;
  if (auto e = integer("waypoint", r.waypoint_index)) return *e;
  if (r.waypoint_index > limits.max_waypoints)
    return makeError("status.waypoint", "beyond the largest plan");
  if (const auto d = j.find("distance_m"); d != j.end()) {
    if (!d->is_number()) return makeError("status.distance_m", "must be a number");
    r.distance_flown_m = *d;
    if (!std::isfinite(r.distance_flown_m) || r.distance_flown_m < 0 ||
        r.distance_flown_m > limits.max_distance_flown_m) {
      return makeError("status.distance_m",
                       "outside 0.." + std::to_string(limits.max_distance_flown_m));
    }
  }
  return r;
}

}  // namespace gs::protocol::ros2
