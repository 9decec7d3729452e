#include "gs/protocol/scenario.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace gs::protocol {
namespace {

// Thrown only inside this file and caught in parseScenario: a YAML tree walk is far clearer
// with early exits than with a Result at every level.
struct ParseFailure {
  Error error;
};

[[noreturn]] void fail(const std::string& field, const std::string& reason) {
  throw ParseFailure{makeError(field, reason)};
}

std::string join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

void rejectUnknownKeys(const YAML::Node& node, const std::string& path,
                       const std::set<std::string>& allowed) {
  if (!node.IsMap()) fail(path, "expected a mapping");
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(join(path, key), "unknown key (allowed: " + list + ")");
    }
  }
}

double readDouble(const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) fail(path, "expected a number");
  double v = 0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(path, "expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(v)) fail(path, "must be finite");
  return v;
}

int readInt(const YAML::Node& node, const std::string& path) {
  const double v = readDouble(node, path);
  if (v != std::floor(v) || std::abs(v) > 1e9) fail(path, "expected an integer");
  return static_cast<int>(v);
}

bool readBool(const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) fail(path, "expected true or false");
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    fail(path, "expected true or false, got '" + node.Scalar() + "'");
  }
}

std::string readString(const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) fail(path, "expected a string");
  return node.Scalar();
}

std::vector<double> readNumbers(const YAML::Node& node, const std::string& path, size_t expected) {
  if (!node.IsSequence() || node.size() != expected) {
    fail(path, "expected a list of " + std::to_string(expected) + " numbers");
  }
  std::vector<double> out;
  for (size_t i = 0; i < node.size(); ++i) {
    out.push_back(readDouble(node[i], path + "[" + std::to_string(i) + "]"));
  }
  return out;
}

Eigen::Vector3d readVec3(const YAML::Node& node, const std::string& path) {
  const auto v = readNumbers(node, path, 3);
  return {v[0], v[1], v[2]};
}

// Assigns `out` from `node[key]` when present.
template <typename T, typename Reader>
void optional(const YAML::Node& node, const std::string& path, const char* key, T& out,
              Reader read) {
  if (const auto child = node[key]) out = read(child, join(path, key));
}

void parseScene(const YAML::Node& n, SceneSpec& s) {
  const std::string p = "scene";
  rejectUnknownKeys(
      n, p,
      {"builtin", "mesh", "scale", "fit", "translation", "up", "center_xy", "ground_to_zero"});
  optional(n, p, "builtin", s.builtin, readString);
  optional(n, p, "mesh", s.mesh, readString);
  optional(n, p, "scale", s.scale, readDouble);
  if (n["fit"]) s.fit = readVec3(n["fit"], "scene.fit");
  optional(n, p, "translation", s.translation, readVec3);
  optional(n, p, "center_xy", s.center_xy, readBool);
  optional(n, p, "ground_to_zero", s.ground_to_zero, readBool);
  if (n["up"]) {
    const auto up = readString(n["up"], "scene.up");
    if (up != "x" && up != "y" && up != "z") fail("scene.up", "expected x, y or z");
    s.up = up[0];
  }
}

void parseBounds(const YAML::Node& n, BoundsSpec& b) {
  rejectUnknownKeys(n, "bounds", {"min", "max"});
  if (!n["min"] || !n["max"]) fail("bounds", "needs both min and max");
  b.min = readVec3(n["min"], "bounds.min");
  b.max = readVec3(n["max"], "bounds.max");
}

void parseMap(const YAML::Node& n, MapSpec& m) {
  const std::string p = "map";
  rejectUnknownKeys(
      n, p, {"voxel", "w_th", "truncation_voxels", "max_weight", "integration", "hit_obstacles"});
  optional(n, p, "voxel", m.voxel, readDouble);
  optional(n, p, "w_th", m.w_th, readDouble);
  optional(n, p, "truncation_voxels", m.truncation_voxels, readInt);
  optional(n, p, "max_weight", m.max_weight, readDouble);
  optional(n, p, "integration", m.integration, readString);
  optional(n, p, "hit_obstacles", m.hit_obstacles, readBool);
}

void parseCamera(const YAML::Node& n, CameraSpec& c) {
  const std::string p = "camera";
  rejectUnknownKeys(n, p,
                    {"width", "height", "fx", "fy", "cx", "cy", "range", "fov", "e_d", "baseline",
                     "noise", "smoothing"});
  optional(n, p, "width", c.width, readInt);
  optional(n, p, "height", c.height, readInt);
  optional(n, p, "fx", c.fx, readDouble);
  optional(n, p, "fy", c.fy, readDouble);
  optional(n, p, "cx", c.cx, readDouble);
  optional(n, p, "cy", c.cy, readDouble);
  if (n["range"]) {
    const auto r = readNumbers(n["range"], "camera.range", 2);
    c.min_range = r[0];
    c.max_range = r[1];
  }
  if (n["fov"]) {
    const auto f = readNumbers(n["fov"], "camera.fov", 2);
    c.fov_h_deg = f[0];
    c.fov_v_deg = f[1];
  }
  optional(n, p, "e_d", c.e_d, readDouble);
  optional(n, p, "baseline", c.baseline, readDouble);
  optional(n, p, "noise", c.noise, readBool);
  optional(n, p, "smoothing", c.smoothing, readBool);
}

void parseUav(const YAML::Node& n, UavSpec& u) {
  const std::string p = "uav";
  rejectUnknownKeys(n, p,
                    {"speed", "collision_radius", "sensing_time", "yaw_rate", "min_altitude",
                     "capture_every", "unknown_clearance", "separation", "separation_margin"});
  optional(n, p, "speed", u.speed, readDouble);
  optional(n, p, "collision_radius", u.collision_radius, readDouble);
  optional(n, p, "sensing_time", u.sensing_time, readDouble);
  optional(n, p, "yaw_rate", u.yaw_rate_deg, readDouble);
  optional(n, p, "min_altitude", u.min_altitude, readDouble);
  optional(n, p, "capture_every", u.capture_every_m, readDouble);
  optional(n, p, "unknown_clearance", u.unknown_clearance, readDouble);
  optional(n, p, "separation", u.separation, readBool);
  optional(n, p, "separation_margin", u.separation_margin, readDouble);
}

void parsePlanner(const YAML::Node& n, PlannerSpec& pl) {
  const std::string p = "planner";
  rejectUnknownKeys(n, p,
                    {"delta_pose", "d_v", "d_v_max", "lambda_tc", "lambda_ic", "replan_fraction",
                     "aggregation_eps", "aggregation_angle", "algorithm", "horizon_clusters",
                     "max_visits_per_ise", "fleet_allocation", "first_cluster", "frontier_shift",
                     "min_member_ises", "explore"});
  optional(n, p, "delta_pose", pl.delta_pose, readDouble);
  optional(n, p, "d_v", pl.d_v, readDouble);
  optional(n, p, "d_v_max", pl.d_v_max, readDouble);
  optional(n, p, "lambda_tc", pl.lambda_tc, readDouble);
  optional(n, p, "lambda_ic", pl.lambda_ic, readDouble);
  optional(n, p, "replan_fraction", pl.replan_fraction, readDouble);
  optional(n, p, "aggregation_eps", pl.aggregation_eps, readDouble);
  optional(n, p, "aggregation_angle", pl.aggregation_angle_deg, readDouble);
  optional(n, p, "algorithm", pl.algorithm, readString);
  optional(n, p, "horizon_clusters", pl.horizon_clusters, readInt);
  optional(n, p, "max_visits_per_ise", pl.max_visits_per_ise, readInt);
  optional(n, p, "fleet_allocation", pl.fleet_allocation, readBool);
  optional(n, p, "first_cluster", pl.first_cluster, readString);
  optional(n, p, "frontier_shift", pl.frontier_shift, readDouble);
  optional(n, p, "min_member_ises", pl.min_member_ises, readInt);
  optional(n, p, "explore", pl.explore, readBool);
}

void parseUavs(const YAML::Node& n, std::vector<UavStartSpec>& uavs) {
  if (!n.IsSequence()) fail("uavs", "expected a list of {start: [x, y, z, yaw]}");
  for (size_t i = 0; i < n.size(); ++i) {
    const std::string p = "uavs[" + std::to_string(i) + "]";
    rejectUnknownKeys(n[i], p, {"start"});
    if (!n[i]["start"]) fail(p + ".start", "missing");
    const auto v = readNumbers(n[i]["start"], p + ".start", 4);
    uavs.push_back(UavStartSpec{Eigen::Vector3d(v[0], v[1], v[2]), v[3]});
  }
}

Status positive(double v, const std::string& field) {
  if (!(v > 0)) return makeError(field, "must be > 0");
  return std::nullopt;
}

}  // namespace

Result<Scenario> parseScenario(const std::string& yaml_text,
                               const std::filesystem::path& file_dir) {
  Scenario s;
  s.file_dir = file_dir;
  try {
    YAML::Node root;
    try {
      root = YAML::Load(yaml_text);
    } catch (const YAML::ParserException& e) {
      return makeError("", std::string("YAML syntax error: ") + e.what());
    }
    if (!root.IsMap()) return makeError("", "a scenario file must be a YAML mapping");
    rejectUnknownKeys(
        root, "",
        {"name", "scene", "bounds", "map", "camera", "uav", "planner", "uavs", "timeout"});
    if (!root["scene"]) fail("scene", "missing (builtin: NAME or mesh: FILE)");
    if (!root["bounds"]) fail("bounds", "missing");
    optional(root, "", "name", s.name, readString);
    parseScene(root["scene"], s.scene);
    parseBounds(root["bounds"], s.bounds);
    if (root["map"]) parseMap(root["map"], s.map);
    if (root["camera"]) parseCamera(root["camera"], s.camera);
    if (root["uav"]) parseUav(root["uav"], s.uav);
    if (root["planner"]) parsePlanner(root["planner"], s.planner);
    if (root["uavs"]) parseUavs(root["uavs"], s.uavs);
    optional(root, "", "timeout", s.timeout_s, readDouble);
  } catch (const ParseFailure& f) {
    return f.error;
  } catch (const YAML::Exception& e) {
    return makeError("", std::string("YAML error: ") + e.what());
  }
  if (auto err = validateScenario(s)) return *err;
  return s;
}

Result<Scenario> loadScenario(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return makeError("", "cannot open scenario file '" + file.string() + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  auto dir = file.parent_path();
  if (dir.empty()) dir = ".";
  auto result = parseScenario(ss.str(), std::filesystem::absolute(dir));
  if (!result.ok()) {
    return makeError(result.error().field, result.error().reason + " (in " + file.string() + ")");
  }
  if (result->name.empty()) result->name = file.stem().string();
  return result;
}

Status validateScenario(const Scenario& s) {
  const bool has_builtin = !s.scene.builtin.empty();
  const bool has_mesh = !s.scene.mesh.empty();
  if (has_builtin == has_mesh) return makeError("scene", "give exactly one of builtin or mesh");
  if (auto e = positive(s.scene.scale, "scene.scale")) return e;
  if (s.scene.fit && (s.scene.fit->array() <= 0).any()) {
    return makeError("scene.fit", "all three sizes must be > 0");
  }
  if ((s.bounds.max.array() <= s.bounds.min.array()).any()) {
    return makeError("bounds", "max must exceed min on every axis");
  }
  if ((s.bounds.max - s.bounds.min).maxCoeff() > 10000) {
    return makeError("bounds", "larger than 10 km on an axis");
  }
  if (auto e = positive(s.map.voxel, "map.voxel")) return e;
  if (s.map.voxel < 0.01 || s.map.voxel > 5)
    return makeError("map.voxel", "must be in [0.01, 5] m");
  if (auto e = positive(s.map.w_th, "map.w_th")) return e;
  if (s.map.truncation_voxels < 1 || s.map.truncation_voxels > 32) {
    return makeError("map.truncation_voxels", "must be in [1, 32]");
  }
  if (!(s.map.max_weight > s.map.w_th)) return makeError("map.max_weight", "must exceed w_th");
  if (s.map.integration != "ray" && s.map.integration != "projective")
    return makeError("map.integration", "expected ray or projective");
  const auto& c = s.camera;
  if (c.width <= 0 || c.width > 4096) return makeError("camera.width", "must be in [1, 4096]");
  if (c.height <= 0 || c.height > 4096) return makeError("camera.height", "must be in [1, 4096]");
  if (auto e = positive(c.fx, "camera.fx")) return e;
  if (auto e = positive(c.fy, "camera.fy")) return e;
  if (c.cx >= c.width) return makeError("camera.cx", "must lie inside the image");
  if (c.cy >= c.height) return makeError("camera.cy", "must lie inside the image");
  if (!(c.min_range > 0 && c.min_range < c.max_range && c.max_range <= 100)) {
    return makeError("camera.range", "need 0 < min < max <= 100 m");
  }
  if (c.e_d < 0) return makeError("camera.e_d", "must be >= 0");
  if (auto e = positive(c.baseline, "camera.baseline")) return e;
  if (auto e = positive(s.uav.speed, "uav.speed")) return e;
  if (auto e = positive(s.uav.collision_radius, "uav.collision_radius")) return e;
  if (s.uav.sensing_time < 0) return makeError("uav.sensing_time", "must be >= 0");
  if (auto e = positive(s.uav.yaw_rate_deg, "uav.yaw_rate")) return e;
  if (s.uav.capture_every_m < 0) return makeError("uav.capture_every", "must be >= 0");
  if (!(s.uav.separation_margin >= 0 && s.uav.separation_margin <= 100)) {
    return makeError("uav.separation_margin", "must be in [0, 100] m");
  }
  if (s.uav.unknown_clearance &&
      !(*s.uav.unknown_clearance >= 0 && *s.uav.unknown_clearance <= s.uav.collision_radius)) {
    return makeError("uav.unknown_clearance", "must be in [0, collision_radius]");
  }
  const auto& p = s.planner;
  if (auto e = positive(p.delta_pose, "planner.delta_pose")) return e;
  if (auto e = positive(p.d_v, "planner.d_v")) return e;
  if (p.d_v_max < p.d_v) return makeError("planner.d_v_max", "must be >= d_v");
  if (p.lambda_tc < 0) return makeError("planner.lambda_tc", "must be >= 0");
  if (p.lambda_ic < 0) return makeError("planner.lambda_ic", "must be >= 0");
  if (!(p.replan_fraction > 0 && p.replan_fraction <= 1)) {
    return makeError("planner.replan_fraction", "must be in (0, 1]");
  }
  if (p.aggregation_eps < 0) return makeError("planner.aggregation_eps", "must be >= 0");
  if (p.aggregation_angle_deg < 0 || p.aggregation_angle_deg > 90) {
    return makeError("planner.aggregation_angle", "must be in [0, 90] degrees");
  }
  if (p.max_visits_per_ise < 1 || p.max_visits_per_ise > 100) {
    return makeError("planner.max_visits_per_ise", "must be in [1, 100]");
  }
  if (p.horizon_clusters < 0 || p.horizon_clusters > 10000) {
    return makeError("planner.horizon_clusters", "must be in [0, 10000]");
  }
  if (p.algorithm != "tsga" && p.algorithm != "nnb") {
    return makeError("planner.algorithm", "expected tsga or nnb");
  }
  if (p.first_cluster != "best" && p.first_cluster != "tour") {
    return makeError("planner.first_cluster", "expected best or tour");
  }
  if (!(p.frontier_shift >= 0 && p.frontier_shift < 1)) {
    return makeError("planner.frontier_shift", "must be in [0, 1)");
  }
  if (p.min_member_ises < 1 || p.min_member_ises > 1000) {
    return makeError("planner.min_member_ises", "must be in [1, 1000]");
  }
  for (size_t i = 0; i < s.uavs.size(); ++i) {
    const auto& pos = s.uavs[i].position;
    if ((pos.array() < s.bounds.min.array()).any() || (pos.array() > s.bounds.max.array()).any()) {
      return makeError("uavs[" + std::to_string(i) + "].start", "outside the bounds");
    }
  }
  if (auto e = positive(s.timeout_s, "timeout")) return e;
  return std::nullopt;
}

Result<std::filesystem::path> resolveMeshPath(const Scenario& s,
                                              const std::filesystem::path& scene_dir) {
  namespace fs = std::filesystem;
  if (s.scene.mesh.empty()) return makeError("scene.mesh", "scenario uses a built-in scene");
  const fs::path mesh(s.scene.mesh);
  if (mesh.is_absolute()) {
    if (fs::exists(mesh)) return mesh;
    return makeError("scene.mesh", "file '" + mesh.string() + "' does not exist");
  }
  std::vector<fs::path> candidates;
  if (!scene_dir.empty()) candidates.push_back(scene_dir / mesh);
  if (const char* env = std::getenv("GS_SCENE_DIR"); env && *env) {
    candidates.push_back(fs::path(env) / mesh);
  }
  if (!s.file_dir.empty()) candidates.push_back(s.file_dir / mesh);
  std::string tried;
  for (const auto& c : candidates) {
    if (fs::exists(c)) return c;
    tried += (tried.empty() ? "" : ", ") + c.string();
  }
  return makeError("scene.mesh",
                   "'" + s.scene.mesh + "' not found (tried: " +
                       (tried.empty() ? "nothing; pass --scene-dir or set GS_SCENE_DIR" : tried) +
                       ")");
}

CameraModel scenarioCamera(const Scenario& s) {
  CameraModel m;
  m.width = static_cast<uint32_t>(s.camera.width);
  m.height = static_cast<uint32_t>(s.camera.height);
  m.fx = s.camera.fx;
  m.fy = s.camera.fy;
  m.cx = s.cxOrCentre();
  m.cy = s.cyOrCentre();
  m.min_range_m = s.camera.min_range;
  m.max_range_m = s.camera.max_range;
  m.T_B_C = Pose::fromIsometry(forwardCameraMount());
  return m;
}

}  // namespace gs::protocol
