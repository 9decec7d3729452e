#include "gs/experiments/start_sampler.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

namespace gs::experiments {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Uniform in [0, 1) from the top 53 bits: the same on every platform.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// SplitMix64 of the start set, so that neighbouring K seed unrelated streams.
std::uint64_t mixSeed(std::uint64_t k) {
  std::uint64_t z = k + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// To 1 / per_unit: n / per_unit is the double nearest that decimal, i.e. what parsing its
// "%.3f" (per_unit 1000) or "%.2f" (100) text gives back.
double roundTo(double v, double per_unit) { return std::round(v * per_unit) / per_unit; }

const char* rejectName(StartReject r) {
  switch (r) {
    case StartReject::kBounds:
      return "outside the shrunk bounds";
    case StartReject::kClearance:
      return "too close to a surface";
    case StartReject::kRange:
      return "structure out of camera range";
    case StartReject::kElevation:
      return "structure outside the vertical field of view";
    case StartReject::kInside:
      return "not in the outside free space";
    case StartReject::kSeparation:
      return "too close to another start";
    case StartReject::kNone:
      break;
  }
  return "accepted";
}

}  // namespace

StartSetConfig startSetConfigFor(const protocol::Scenario& s) {
  StartSetConfig c;
  c.bounds = Eigen::AlignedBox3d(s.bounds.min, s.bounds.max);
  c.collision_radius = s.uav.collision_radius;
  c.min_altitude = s.uav.min_altitude;
  c.min_range = s.camera.min_range;
  c.max_range = s.camera.max_range;
  c.max_elevation_deg = std::max(1.0, s.camera.fov_v_deg / 2.0 - 5.0);
  c.min_separation_m = std::max(3.0, 3.0 * s.uav.collision_radius);
  return c;
}

sim::TriangleMesh structureOf(const sim::TriangleMesh& scene) {
  sim::TriangleMesh out;
  const Eigen::AlignedBox3f box = scene.bounds();
  if (box.isEmpty()) return out;
  const float floor = box.min().z(), tol = 1e-3f;
  out.vertices = scene.vertices;
  for (std::size_t f = 0; f < scene.faces.size(); ++f) {
    const Eigen::Vector3i& t = scene.faces[f];
    bool flat = std::abs(scene.faceNormal(f).z()) > 0.999f;
    for (int k = 0; k < 3 && flat; ++k) flat = scene.vertices[t[k]].z() <= floor + tol;
    if (!flat) out.faces.push_back(t);
  }
  return out;
}

struct StartSampler::Impl {
  StartSetConfig config;
  sim::RaycastScene scene;      // everything: clearance and the outside test
  sim::RaycastScene structure;  // without the ground: range and yaw
  std::vector<Eigen::Vector3f> escape_dirs;
  Eigen::AlignedBox3d region;  // where candidates are drawn
  double clearance = 0.0, near = 0.0, far = 0.0;
};

StartSampler::StartSampler(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StartSampler::StartSampler(StartSampler&&) noexcept = default;
StartSampler& StartSampler::operator=(StartSampler&&) noexcept = default;
StartSampler::~StartSampler() = default;

const StartSetConfig& StartSampler::config() const { return impl_->config; }

protocol::Result<StartSampler> StartSampler::build(const sim::TriangleMesh& scene,
                                                   const StartSetConfig& c) {
  if (!(c.collision_radius > 0.0) || !(c.clearance_factor >= 1.0))
    return protocol::makeError("start set", "needs a collision radius > 0, clearance >= 1 radius");
  if (!(c.min_separation_m >= 2.0 * c.collision_radius))
    return protocol::makeError("start set", "separation must be at least 2 collision radii");
  if (c.escape_rays < 1 || c.min_escaping < 1 || c.min_escaping > c.escape_rays ||
      c.max_draws_per_uav < 1)
    return protocol::makeError("start set", "bad ray or draw counts");
  const sim::TriangleMesh structure = structureOf(scene);
  if (structure.empty())
    return protocol::makeError("start set", "the scene has no structure above its ground");
  auto full = sim::RaycastScene::build(scene);
  if (!full) return full.error();
  auto st = sim::RaycastScene::build(structure);
  if (!st) return st.error();
  auto impl = std::unique_ptr<Impl>(new Impl{c, std::move(*full), std::move(*st), {}, {}});
  impl->clearance = c.clearance_factor * c.collision_radius;
  impl->near = std::max(impl->clearance, c.min_range);
  impl->far = c.max_range - c.range_margin;
  if (!(impl->far > impl->near))
    return protocol::makeError("start set", "camera range minus its margin is below the clearance");
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(c.collision_radius);
  Eigen::Vector3d lo = c.bounds.min() + margin, hi = c.bounds.max() - margin;
  lo.z() = c.bounds.min().z() + std::max(c.collision_radius, c.min_altitude);
  if ((hi.array() <= lo.array()).any())
    return protocol::makeError("start set", "the bounds are too small for the collision radius");
  impl->region = Eigen::AlignedBox3d(lo, hi);
  // Fibonacci directions over the upper hemisphere, the horizon included.
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < c.escape_rays; ++i) {
    const double z = (i + 0.5) / c.escape_rays;
    const double r = std::sqrt(1.0 - z * z);
    impl->escape_dirs.emplace_back(static_cast<float>(r * std::cos(golden * i)),
                                   static_cast<float>(r * std::sin(golden * i)),
                                   static_cast<float>(z));
  }
  return StartSampler(std::move(impl));
}

StartReject StartSampler::check(const Eigen::Vector3d& p,
                                const std::vector<protocol::UavStartSpec>& others,
                                double* yaw_deg) const {
  const Impl& m = *impl_;
  if (!m.region.contains(p)) return StartReject::kBounds;
  for (const auto& o : others) {
    if ((o.position - p).norm() < m.config.min_separation_m) return StartReject::kSeparation;
  }
  const Eigen::Vector3f pf = p.cast<float>();
  if (m.scene.closestPoint(pf, static_cast<float>(m.clearance)).found())
    return StartReject::kClearance;
  const sim::ClosestPoint nearest = m.structure.closestPoint(pf, static_cast<float>(m.far));
  if (!nearest.found() || nearest.distance < m.near) return StartReject::kRange;
  const Eigen::Vector3d d = nearest.point.cast<double>() - p;
  const double horizontal = std::hypot(d.x(), d.y());
  if (std::atan2(std::abs(d.z()), horizontal) > m.config.max_elevation_deg * kDeg)
    return StartReject::kElevation;
  int escaping = 0;
  for (const Eigen::Vector3f& dir : m.escape_dirs) {
    sim::Ray ray;
    ray.origin = pf;
    ray.direction = dir;
    if (!m.scene.occluded(ray) && ++escaping >= m.config.min_escaping) break;
  }
  if (escaping < m.config.min_escaping) return StartReject::kInside;
  if (yaw_deg != nullptr) *yaw_deg = roundTo(std::atan2(d.y(), d.x()) / kDeg, 100.0);
  return StartReject::kNone;
}

protocol::Result<std::vector<protocol::UavStartSpec>> StartSampler::draw(std::uint64_t start_set,
                                                                         int n) const {
  if (start_set == 0) return protocol::makeError("start set", "0 means the scenario's own starts");
  if (n < 1) return protocol::makeError("start set", "needs at least one UAV");
  const Impl& m = *impl_;
  std::mt19937_64 rng(mixSeed(start_set));
  std::vector<protocol::UavStartSpec> out;
  const Eigen::Vector3d lo = m.region.min(), size = m.region.sizes();
  for (int uav = 0; uav < n; ++uav) {
    int rejected[7] = {};
    bool placed = false;
    for (int draw = 0; draw < m.config.max_draws_per_uav && !placed; ++draw) {
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) p[k] = roundTo(lo[k] + uniform01(rng) * size[k], 1000.0);
      double yaw = 0.0;
      const StartReject r = check(p, out, &yaw);
      if (r == StartReject::kNone) {
        out.push_back({p, yaw});
        placed = true;
      } else {
        ++rejected[static_cast<int>(r)];
      }
    }
    if (!placed) {
      std::string why;
      for (int r = 1; r < 7; ++r) {
        if (rejected[r] == 0) continue;
        why += (why.empty() ? "" : ", ") + std::to_string(rejected[r]) + " " +
               rejectName(static_cast<StartReject>(r));
      }
      return protocol::makeError("start set " + std::to_string(start_set),
                                 "no valid start for UAV " + std::to_string(uav) + " after " +
                                     std::to_string(m.config.max_draws_per_uav) + " draws (" + why +
                                     "); fewer UAVs or wider bounds may fit");
    }
  }
  return out;
}

protocol::Result<std::string> scenarioWithStarts(const std::string& yaml_text,
                                                 const protocol::Scenario& scenario,
                                                 const std::vector<protocol::UavStartSpec>& starts,
                                                 const std::filesystem::path& scene_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return protocol::makeError("scenario", e.what());
  }
  if (!root.IsMap()) return protocol::makeError("scenario", "expected a YAML map");
  if (!scenario.scene.mesh.empty()) {
    auto mesh = protocol::resolveMeshPath(scenario, scene_dir);
    if (!mesh) return mesh.error();
    root["scene"]["mesh"] = std::filesystem::absolute(*mesh).string();
  }
  YAML::Node list(YAML::NodeType::Sequence);
  for (const auto& s : starts) {
    YAML::Node pose(YAML::NodeType::Sequence);
    pose.SetStyle(YAML::EmitterStyle::Flow);
    char buf[32];
    for (int k = 0; k < 3; ++k) {
      std::snprintf(buf, sizeof buf, "%.3f", s.position[k]);
      pose.push_back(std::string(buf));
    }
    std::snprintf(buf, sizeof buf, "%.2f", s.yaw_deg);
    pose.push_back(std::string(buf));
    YAML::Node entry(YAML::NodeType::Map);
    entry.SetStyle(YAML::EmitterStyle::Flow);
    entry["start"] = pose;
    list.push_back(entry);
  }
  root["uavs"] = list;
  YAML::Emitter out;
  out << root;
  if (!out.good()) return protocol::makeError("scenario", out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

}  // namespace gs::experiments
