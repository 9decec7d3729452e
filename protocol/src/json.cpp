#include "gs/protocol/json.h"

#include <array>
#include <cmath>
#include <limits>

namespace gs::protocol {
namespace {

using nlohmann::json;

// Reads fields of one JSON object, remembering the first error; later reads are no-ops.
class FieldReader {
 public:
  FieldReader(const json& j, std::string path, Status* err) : j_(j), path_(std::move(path)) {
    err_ = err;
    if (!*err_ && !j_.is_object()) fail("", "must be a JSON object");
  }

  std::string fieldName(const std::string& key) const {
    return path_.empty() ? key : (key.empty() ? path_ : path_ + "." + key);
  }

  const json* find(const std::string& key, bool required = true) {
    if (*err_) return nullptr;
    auto it = j_.find(key);
    if (it == j_.end()) {
      if (required) fail(key, "missing");
      return nullptr;
    }
    return &*it;
  }

  void number(const std::string& key, double& out) {
    const json* v = find(key);
    if (!v) return;
    if (!v->is_number()) return fail(key, "must be a number");
    out = v->get<double>();
  }

  template <typename Int>
  void integer(const std::string& key, Int& out) {
    const json* v = find(key);
    if (!v) return;
    if (!v->is_number_integer()) return fail(key, "must be an integer");
    if (v->is_number_unsigned()) {
      const uint64_t u = v->get<uint64_t>();
      if (u > static_cast<uint64_t>(std::numeric_limits<Int>::max())) {
        return fail(key, "out of range");
      }
      out = static_cast<Int>(u);
      return;
    }
    const int64_t s = v->get<int64_t>();
    if (s < static_cast<int64_t>(std::numeric_limits<Int>::min()) ||
        (s > 0 &&
         static_cast<uint64_t>(s) > static_cast<uint64_t>(std::numeric_limits<Int>::max()))) {
      return fail(key, "out of range");
    }
    out = static_cast<Int>(s);
  }

  void boolean(const std::string& key, bool& out) {
    const json* v = find(key);
    if (!v) return;
    if (!v->is_boolean()) return fail(key, "must be true or false");
    out = v->get<bool>();
  }

  void string(const std::string& key, std::string& out) {
    const json* v = find(key);
    if (!v) return;
    if (!v->is_string()) return fail(key, "must be a string");
    out = v->get<std::string>();
  }

  void vector3(const std::string& key, Eigen::Vector3d& out) {
    const json* v = find(key);
    if (!v) return;
    if (!v->is_array() || v->size() != 3) return fail(key, "must be an array of 3 numbers");
    for (int i = 0; i < 3; ++i) {
      if (!(*v)[i].is_number()) return fail(key, "must be an array of 3 numbers");
      out[i] = (*v)[i].get<double>();
    }
  }

  void fail(const std::string& key, const std::string& reason) {
    if (!*err_) *err_ = makeError(fieldName(key), reason);
  }

  bool ok() const { return !*err_; }

 private:
  const json& j_;
  std::string path_;
  Status* err_;
};

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

void readPoseObject(const json& j, const std::string& path, Pose& out, Status* err) {
  FieldReader pr(j, path, err);
  pr.vector3("translation", out.translation);
  const json* q = pr.find("rotation");
  if (!q) return;
  FieldReader qr(*q, pr.fieldName("rotation"), err);
  double x = 0, y = 0, z = 0, w = 1;
  qr.number("x", x);
  qr.number("y", y);
  qr.number("z", z);
  qr.number("w", w);
  out.rotation = Eigen::Quaterniond(w, x, y, z);
}

void readPose(FieldReader& r, const std::string& key, Pose& out, Status* err) {
  if (const json* v = r.find(key)) readPoseObject(*v, r.fieldName(key), out, err);
}

void readCamera(const json& j, const std::string& path, CameraModel& c, Status* err) {
  FieldReader r(j, path, err);
  r.integer("width", c.width);
  r.integer("height", c.height);
  r.number("fx", c.fx);
  r.number("fy", c.fy);
  r.number("cx", c.cx);
  r.number("cy", c.cy);
  r.number("min_range", c.min_range_m);
  r.number("max_range", c.max_range_m);
  readPose(r, "T_B_C", c.T_B_C, err);
}

void readWaypoint(const json& j, const std::string& path, Waypoint& w, Status* err) {
  FieldReader r(j, path, err);
  r.number("x", w.position_W.x());
  r.number("y", w.position_W.y());
  r.number("z", w.position_W.z());
  r.number("yaw", w.yaw_rad);
  r.boolean("capture", w.capture);
  r.number("hold_s", w.hold_s);
}

template <typename T>
Result<T> finish(T value, const Status& err) {
  if (err) return *err;
  return value;
}

constexpr char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

}  // namespace

json toJson(const Pose& m) {
  const Eigen::Quaterniond& q = m.rotation;
  return {{"translation", vec(m.translation)},
          {"rotation", {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}};
}

json toJson(const CameraModel& m) {
  return {{"width", m.width},
          {"height", m.height},
          {"fx", m.fx},
          {"fy", m.fy},
          {"cx", m.cx},
          {"cy", m.cy},
          {"min_range", m.min_range_m},
          {"max_range", m.max_range_m},
          {"T_B_C", toJson(m.T_B_C)}};
}

json toJson(const UavHello& m) {
  return {
      {"uav_id", m.uav_id}, {"protocol_version", m.protocol_version}, {"camera", toJson(m.camera)}};
}

json toJson(const DepthFrame& m, bool include_depth) {
  json image = {{"width", m.image.width}, {"height", m.image.height}};
  if (include_depth) image["depth_mm_b64"] = base64Encode(m.image.depth_mm);
  return {{"uav_id", m.uav_id},
          {"seq", m.seq},
          {"stamp_ns", m.stamp_ns},
          {"T_W_B", toJson(m.T_W_B)},
          {"image", std::move(image)}};
}

json toJson(const UavState& m) {
  return {{"uav_id", m.uav_id},
          {"stamp_ns", m.stamp_ns},
          {"T_W_B", toJson(m.T_W_B)},
          {"velocity_W", vec(m.velocity_W)},
          {"status", std::string(toString(m.status))},
          {"plan_id", m.plan_id},
          {"waypoint_index", m.waypoint_index},
          {"distance_flown_m", m.distance_flown_m}};
}

json toJson(const Waypoint& m) {
  return {{"x", m.position_W.x()}, {"y", m.position_W.y()}, {"z", m.position_W.z()},
          {"yaw", m.yaw_rad},      {"capture", m.capture},  {"hold_s", m.hold_s}};
}

json toJson(const PathAssignment& m) {
  json waypoints = json::array();
  for (const Waypoint& w : m.waypoints) waypoints.push_back(toJson(w));
  return {{"uav_id", m.uav_id}, {"plan_id", m.plan_id}, {"waypoints", std::move(waypoints)}};
}

json toJson(const MissionState& m) {
  return {{"phase", std::string(toString(m.phase))},
          {"sim_time_ns", m.sim_time_ns},
          {"ises_left", m.ises_left},
          {"frames_integrated", m.frames_integrated}};
}

json toJson(const ClockTick& m) {
  json plans = json::array();
  for (const PlanRef& p : m.plans) {
    plans.push_back(
        {{"uav_id", p.uav_id}, {"plan_id", p.plan_id}, {"frames_acked", p.frames_acked}});
  }
  return {{"step_id", m.step_id},
          {"sim_time_ns", m.sim_time_ns},
          {"step_ns", m.step_ns},
          {"hold_ns", m.hold_ns},
          {"plans", std::move(plans)}};
}

json toJson(const StepDone& m) {
  return {{"uav_id", m.uav_id},
          {"step_id", m.step_id},
          {"last_frame_seq", m.last_frame_seq},
          {"state", toJson(m.state)}};
}

template <>
Result<Pose> fromJson<Pose>(const json& j) {
  Status err;
  Pose p;
  readPoseObject(j, "", p, &err);
  return finish(std::move(p), err);
}

template <>
Result<CameraModel> fromJson<CameraModel>(const json& j) {
  Status err;
  CameraModel c;
  readCamera(j, "", c, &err);
  return finish(std::move(c), err);
}

template <>
Result<UavHello> fromJson<UavHello>(const json& j) {
  Status err;
  UavHello m;
  FieldReader r(j, "", &err);
  r.integer("uav_id", m.uav_id);
  r.integer("protocol_version", m.protocol_version);
  if (const json* c = r.find("camera")) readCamera(*c, "camera", m.camera, &err);
  return finish(std::move(m), err);
}

template <>
Result<DepthFrame> fromJson<DepthFrame>(const json& j) {
  Status err;
  DepthFrame m;
  FieldReader r(j, "", &err);
  r.integer("uav_id", m.uav_id);
  r.integer("seq", m.seq);
  r.integer("stamp_ns", m.stamp_ns);
  readPose(r, "T_W_B", m.T_W_B, &err);
  if (const json* image = r.find("image", /*required=*/false)) {
    FieldReader ir(*image, "image", &err);
    ir.integer("width", m.image.width);
    ir.integer("height", m.image.height);
    if (const json* d = ir.find("depth_mm_b64", /*required=*/false)) {
      if (!d->is_string()) {
        ir.fail("depth_mm_b64", "must be a base64 string");
      } else if (auto decoded = base64DecodeU16(d->get_ref<const std::string&>())) {
        m.image.depth_mm = std::move(decoded).value();
      } else {
        ir.fail("depth_mm_b64", decoded.error().reason);
      }
    }
  }
  return finish(std::move(m), err);
}

template <>
Result<UavState> fromJson<UavState>(const json& j) {
  Status err;
  UavState m;
  FieldReader r(j, "", &err);
  r.integer("uav_id", m.uav_id);
  r.integer("stamp_ns", m.stamp_ns);
  readPose(r, "T_W_B", m.T_W_B, &err);
  r.vector3("velocity_W", m.velocity_W);
  std::string status;
  r.string("status", status);
  if (r.ok()) {
    if (auto s = uavStatusFromString(status)) {
      m.status = *s;
    } else {
      r.fail("status", s.error().reason);
    }
  }
  r.integer("plan_id", m.plan_id);
  r.integer("waypoint_index", m.waypoint_index);
  r.number("distance_flown_m", m.distance_flown_m);
  return finish(std::move(m), err);
}

template <>
Result<Waypoint> fromJson<Waypoint>(const json& j) {
  Status err;
  Waypoint w;
  readWaypoint(j, "", w, &err);
  return finish(std::move(w), err);
}

template <>
Result<PathAssignment> fromJson<PathAssignment>(const json& j) {
  Status err;
  PathAssignment m;
  FieldReader r(j, "", &err);
  r.integer("uav_id", m.uav_id);
  r.integer("plan_id", m.plan_id);
  if (const json* w = r.find("waypoints")) {
    if (!w->is_array()) {
      r.fail("waypoints", "must be an array");
    } else {
      m.waypoints.resize(w->size());
      for (size_t i = 0; i < w->size() && !err; ++i) {
        readWaypoint((*w)[i], "waypoints[" + std::to_string(i) + "]", m.waypoints[i], &err);
      }
    }
  }
  return finish(std::move(m), err);
}

template <>
Result<MissionState> fromJson<MissionState>(const json& j) {
  Status err;
  MissionState m;
  FieldReader r(j, "", &err);
  std::string phase;
  r.string("phase", phase);
  if (r.ok()) {
    if (auto p = missionPhaseFromString(phase)) {
      m.phase = *p;
    } else {
      r.fail("phase", p.error().reason);
    }
  }
  r.integer("sim_time_ns", m.sim_time_ns);
  r.integer("ises_left", m.ises_left);
  r.integer("frames_integrated", m.frames_integrated);
  return finish(std::move(m), err);
}

template <>
Result<ClockTick> fromJson<ClockTick>(const json& j) {
  Status err;
  ClockTick m;
  FieldReader r(j, "", &err);
  r.integer("step_id", m.step_id);
  r.integer("sim_time_ns", m.sim_time_ns);
  r.integer("step_ns", m.step_ns);
  r.integer("hold_ns", m.hold_ns);
  if (const json* plans = r.find("plans")) {
    if (!plans->is_array()) {
      r.fail("plans", "must be an array");
    } else {
      m.plans.resize(plans->size());
      for (size_t i = 0; i < plans->size() && !err; ++i) {
        FieldReader pr((*plans)[i], "plans[" + std::to_string(i) + "]", &err);
        pr.integer("uav_id", m.plans[i].uav_id);
        pr.integer("plan_id", m.plans[i].plan_id);
        pr.integer("frames_acked", m.plans[i].frames_acked);
      }
    }
  }
  return finish(std::move(m), err);
}

template <>
Result<StepDone> fromJson<StepDone>(const json& j) {
  Status err;
  StepDone m;
  FieldReader r(j, "", &err);
  r.integer("uav_id", m.uav_id);
  r.integer("step_id", m.step_id);
  r.integer("last_frame_seq", m.last_frame_seq);
  if (const json* state = r.find("state")) {
    auto s = fromJson<UavState>(*state);
    if (s.ok()) {
      m.state = std::move(s).value();
    } else {
      r.fail("state." + s.error().field, s.error().reason);
    }
  }
  return finish(std::move(m), err);
}

Result<UavStatus> uavStatusFromString(std::string_view s) {
  for (int i = 0; i < kUavStatusCount; ++i) {
    if (toString(static_cast<UavStatus>(i)) == s) return static_cast<UavStatus>(i);
  }
  return makeError("status", "unknown UAV status '" + std::string(s) +
                                 "' (idle, flying, capturing, done, lost)");
}

Result<MissionPhase> missionPhaseFromString(std::string_view s) {
  for (int i = 0; i < kMissionPhaseCount; ++i) {
    if (toString(static_cast<MissionPhase>(i)) == s) return static_cast<MissionPhase>(i);
  }
  return makeError("phase", "unknown mission phase '" + std::string(s) +
                                "' (waiting, running, complete, aborted)");
}

std::string base64Encode(const std::vector<uint16_t>& samples) {
  // Little-endian bytes regardless of host order, so the text is portable.
  std::string out;
  out.reserve((samples.size() * 2 + 2) / 3 * 4);
  const size_t n = samples.size() * 2;
  auto byte = [&](size_t i) -> uint32_t {
    const uint16_t s = samples[i / 2];
    return (i % 2 == 0) ? (s & 0xFFu) : (s >> 8);
  };
  for (size_t i = 0; i < n; i += 3) {
    const uint32_t b0 = byte(i);
    const uint32_t b1 = i + 1 < n ? byte(i + 1) : 0;
    const uint32_t b2 = i + 2 < n ? byte(i + 2) : 0;
    const uint32_t triple = (b0 << 16) | (b1 << 8) | b2;
    out.push_back(kB64[(triple >> 18) & 63]);
    out.push_back(kB64[(triple >> 12) & 63]);
    out.push_back(i + 1 < n ? kB64[(triple >> 6) & 63] : '=');
    out.push_back(i + 2 < n ? kB64[triple & 63] : '=');
  }
  return out;
}

Result<std::vector<uint16_t>> base64DecodeU16(std::string_view text) {
  static const std::array<int8_t, 256> table = [] {
    std::array<int8_t, 256> t{};
    t.fill(-1);
    for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(kB64[i])] = static_cast<int8_t>(i);
    return t;
  }();
  if (text.size() % 4 != 0) return makeError("", "base64 length is not a multiple of 4");
  std::vector<uint8_t> bytes;
  bytes.reserve(text.size() / 4 * 3);
  for (size_t i = 0; i < text.size(); i += 4) {
    int v[4];
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = text[i + k];
      const bool last_quad = i + 4 == text.size();
      if (c == '=' && last_quad && k >= 2) {
        v[k] = 0;
        ++pad;
        continue;
      }
      if (pad > 0) return makeError("", "base64 padding in the middle");
      v[k] = table[static_cast<unsigned char>(c)];
      if (v[k] < 0) return makeError("", "invalid base64 character");
    }
    const uint32_t triple =
        (uint32_t(v[0]) << 18) | (uint32_t(v[1]) << 12) | (uint32_t(v[2]) << 6) | uint32_t(v[3]);
    bytes.push_back(static_cast<uint8_t>(triple >> 16));
    if (pad < 2) bytes.push_back(static_cast<uint8_t>(triple >> 8));
    if (pad < 1) bytes.push_back(static_cast<uint8_t>(triple));
  }
  if (bytes.size() % 2 != 0) return makeError("", "odd number of bytes for uint16 samples");
  std::vector<uint16_t> out(bytes.size() / 2);
  for (size_t i = 0; i < out.size(); ++i) {
    out[i] = static_cast<uint16_t>(bytes[2 * i] | (bytes[2 * i + 1] << 8));
  }
  return out;
}

}  // namespace gs::protocol
