#include "gs/planner/viewpoints/viewpoints.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

namespace gs::planner {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

bool poseSees(const PlannerMap& map, const Pose4& pose, const IseInput& ise,
              const ViewpointConfig& c) {
  return c.camera.sees(pose, ise.position_W, c.fov_margin_deg) &&
         map.isLineOfSightClear(pose.position_W, ise.voxel);
}

std::vector<Eigen::Vector3d> candidateDirections(const Eigen::Vector3d& n,
                                                 const ViewpointConfig& c) {
  std::vector<Eigen::Vector3d> dirs = {n};
  Eigen::Vector3d u1 = n.cross(Eigen::Vector3d::UnitZ());
  if (u1.norm() < 1e-6) u1 = n.cross(Eigen::Vector3d::UnitX());
  u1.normalize();
  const Eigen::Vector3d u2 = n.cross(u1).normalized();
  for (double tilt_deg : c.tilt_angles_deg) {
    const double a = tilt_deg * kDegToRad;
    std::vector<Eigen::Vector3d> ring;
    for (int k = 0; k < c.tilt_azimuths; ++k) {
      const double b = 2.0 * 3.14159265358979323846 * k / c.tilt_azimuths;
      ring.push_back(std::cos(a) * n + std::sin(a) * (std::cos(b) * u1 + std::sin(b) * u2));
    }
    // A horizontal camera sees best along the horizontal: try the flattest tilts first.
    std::stable_sort(ring.begin(), ring.end(),
                     [](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
                       return std::abs(x.z()) < std::abs(y.z()) - 1e-12;
                     });
    dirs.insert(dirs.end(), ring.begin(), ring.end());
  }
  // Floors and roofs: n_v is near vertical, and a horizontal camera cannot see the ISE from
  // along it. Flatten the direction to the steepest elevation the vertical FOV allows, first
  // keeping n_v's own azimuth, then around the circle.
  const double e_max = (0.5 * c.camera.vertical_fov_deg - c.fov_margin_deg - 1.0) * kDegToRad;
  // Walls whose known free space ends just above the ISE (the upper frontier of what the
  // fleet has seen: a horizontal camera maps free space only within its vertical FOV): look up
  // at the ISE from below, at the steepest elevation the FOV allows, where space is known.
  const Eigen::Vector3d n_flat(n.x(), n.y(), 0.0);
  if (e_max > 0.0 && n_flat.norm() > std::cos(e_max)) {
    const Eigen::Vector3d h = n_flat.normalized();
    dirs.push_back(std::cos(e_max) * h - std::sin(e_max) * Eigen::Vector3d::UnitZ());
  }
  // Ring at elevation `elevation` around the vertical, starting at n_v's azimuth and
  // alternating to either side of it.
  const double a0 = std::hypot(n.x(), n.y()) > 1e-6 ? std::atan2(n.y(), n.x()) : 0.0;
  auto ring = [&](double elevation, int azimuths, int first) {
    for (int k = first; k < azimuths; ++k) {
      const double b =
          a0 + 2.0 * 3.14159265358979323846 * ((k + 1) / 2) / azimuths * (k % 2 == 0 ? 1.0 : -1.0);
      dirs.emplace_back(std::cos(elevation) * std::cos(b), std::cos(elevation) * std::sin(b),
                        std::sin(elevation));
    }
  };
  if (e_max > 0.0 && std::abs(n.z()) > std::sin(e_max))
    ring(n.z() > 0.0 ? e_max : -e_max, c.tilt_azimuths, 0);
  // Last resort for an ISE on the upper frontier of what is known, whatever its n_v (a lone
  // UAV maps little above itself, so n_v of the top row often points up into unknown space):
  // look up at it from anywhere around and below, at the steepest elevation the FOV allows.
  if (e_max > 0.0 && n.z() > -std::sin(e_max)) {
    const bool looked_along_n = n_flat.norm() > std::cos(e_max);  // the first one is above
    ring(-e_max, 2 * c.tilt_azimuths, looked_along_n ? 1 : 0);
  }
  return dirs;
}

std::vector<double> candidateDistances(const ViewpointConfig& c) {
  std::vector<double> out = {c.delta_pose};
  const double lo = c.camera.min_range, hi = c.camera.max_range;
  for (double f : c.distance_factors) {
    const double d = std::clamp(f * c.delta_pose, lo, hi);
    if (std::none_of(out.begin(), out.end(), [&](double e) { return std::abs(e - d) < 1e-6; }))
      out.push_back(d);
  }
  return out;
}

}  // namespace

double viewpointReach(const ViewpointConfig& config) {
  const std::vector<double> distances = candidateDistances(config);
  const double d = *std::max_element(distances.begin(), distances.end());
  const double half_height_tan =
      std::tan((0.5 * config.camera.vertical_fov_deg - config.fov_margin_deg) * kDegToRad);
  return d * (1.0 + config.frontier_shift * std::abs(half_height_tan));
}

double yawFacing(const Eigen::Vector3d& p_W, const Eigen::Vector3d& target_W) {
  return std::atan2(target_W.y() - p_W.y(), target_W.x() - p_W.x());
}

Status validate(const ViewpointConfig& c) {
  if (!c.camera.valid())
    return Status::error(ErrorCode::kBadArgument,
                         "viewpoints: camera needs FOVs in (0, 180) deg and 0 <= min < max range");
  if (!(c.delta_pose > 0.0))
    return Status::error(ErrorCode::kBadArgument, "viewpoints: delta_pose must be > 0");
  if (!(c.fov_margin_deg >= 0.0 && c.fov_margin_deg < 0.5 * c.camera.vertical_fov_deg))
    return Status::error(ErrorCode::kBadArgument, "viewpoints: FOV margin out of range");
  if (!(c.merge_distance >= 0.0) || !(c.merge_angle_deg >= 0.0 && c.merge_angle_deg < 180.0))
    return Status::error(ErrorCode::kBadArgument, "viewpoints: bad aggregation epsilon/angle");
  if (!(c.frontier_shift >= 0.0 && c.frontier_shift < 1.0))
    return Status::error(ErrorCode::kBadArgument, "viewpoints: frontier_shift must be in [0, 1)");
  if (c.tilt_azimuths < 1)
    return Status::error(ErrorCode::kBadArgument, "viewpoints: tilt_azimuths must be >= 1");
  return Status::success();
}

ViewpointResult generateViewpoints(const PlannerMap& map, std::span<const IseInput> ises,
                                   const ViewpointConfig& config, const ParallelFor& parallel_for) {
  ViewpointResult result;
  result.status = validate(config);
  if (!result.status.ok()) return result;
  const std::vector<double> distances = candidateDistances(config);
  // The image's half-height at unit distance, inside the FOV margin: the smaller half-extent,
  // so a shifted frame keeps its ISE in view whichever way the frontier runs.
  const double half_height_tan =
      std::tan((0.5 * config.camera.vertical_fov_deg - config.fov_margin_deg) * kDegToRad);
  std::vector<std::optional<Viewpoint>> found(ises.size());
  runParallel(parallel_for, ises.size(), [&](std::size_t i) {
    const IseInput& ise = ises[i];
    if (!isFinite(ise.position_W) || !isFinite(ise.n_v) || ise.n_v.norm() < 1e-9) return;
    const Eigen::Vector3d n = ise.n_v.normalized();
    const bool has_frontier =
        config.frontier_shift > 0.0 && isFinite(ise.frontier_W) && ise.frontier_W.norm() > 0.5;
    bool nominal = true;
    for (const Eigen::Vector3d& dir : candidateDirections(n, config)) {
      // Across the line of sight: the frame slides over the surface towards its unknown part.
      Eigen::Vector3d t = Eigen::Vector3d::Zero();
      if (has_frontier) t = ise.frontier_W - ise.frontier_W.dot(dir) * dir;
      const bool shift = t.norm() > 0.5;
      if (shift) t.normalize();
      for (double d : distances) {
        for (double s : {shift ? config.frontier_shift * d * half_height_tan : 0.0, 0.0}) {
          const Eigen::Vector3d aim = ise.position_W + s * t;
          const Eigen::Vector3d p = aim + d * dir;
          const Pose4 pose{p, yawFacing(p, aim)};
          if (map.isPoseFree(p) && poseSees(map, pose, ise, config)) {
            Viewpoint vp;
            vp.pose = pose;
            vp.direction_W = dir;
            vp.source_ises = {static_cast<std::uint32_t>(i)};
            vp.nominal = nominal;
            found[i] = std::move(vp);
            return;
          }
          if (!shift) break;  // the centred pose was just tried
        }
        nominal = false;
      }
    }
  });
  for (std::size_t i = 0; i < found.size(); ++i) {
    if (found[i]) {
      result.alternatives_used += found[i]->nominal ? 0 : 1;
      result.viewpoints.push_back(std::move(*found[i]));
    } else {
      result.unreachable.push_back(static_cast<std::uint32_t>(i));
    }
  }
  return result;
}

std::vector<Viewpoint> aggregateViewpoints(const PlannerMap& map, std::span<const IseInput> ises,
                                           std::span<const Viewpoint> viewpoints,
                                           const ViewpointConfig& config) {
  std::vector<Viewpoint> out;
  const double eps = config.merge_distance;
  const double cos_theta = std::cos(config.merge_angle_deg * kDegToRad);
  const double cell = std::max(eps, 1e-3);
  auto key = [&](const Eigen::Vector3d& p) {
    return mapping::Index3(static_cast<int>(std::floor(p.x() / cell)),
                           static_cast<int>(std::floor(p.y() / cell)),
                           static_cast<int>(std::floor(p.z() / cell)));
  };
  std::unordered_map<mapping::Index3, std::vector<std::size_t>, mapping::Index3Hash> grid;
  for (std::size_t i = 0; i < viewpoints.size(); ++i)
    grid[key(viewpoints[i].pose.position_W)].push_back(i);
  std::vector<bool> merged(viewpoints.size(), false);
  for (std::size_t i = 0; i < viewpoints.size(); ++i) {
    if (merged[i]) continue;
    const Viewpoint& seed = viewpoints[i];
    std::vector<std::size_t> group = {i};
    const mapping::Index3 k = key(seed.pose.position_W);
    for (int z = -1; z <= 1; ++z)
      for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) {
          const auto it = grid.find(k + mapping::Index3(x, y, z));
          if (it == grid.end()) continue;
          for (std::size_t j : it->second) {
            if (j <= i || merged[j]) continue;
            const Viewpoint& o = viewpoints[j];
            if ((o.pose.position_W - seed.pose.position_W).norm() < eps &&
                o.direction_W.dot(seed.direction_W) >= cos_theta)
              group.push_back(j);
          }
        }
    std::sort(group.begin(), group.end());
    for (std::size_t j : group) merged[j] = true;
    if (group.size() == 1) {
      out.push_back(seed);
      continue;
    }
    Viewpoint m;
    m.pose.position_W.setZero();
    Eigen::Vector3d dir = Eigen::Vector3d::Zero();
    double s = 0.0, c = 0.0;
    m.nominal = true;
    for (std::size_t j : group) {
      const Viewpoint& v = viewpoints[j];
      m.pose.position_W += v.pose.position_W;
      dir += v.direction_W;
      s += std::sin(v.pose.yaw);
      c += std::cos(v.pose.yaw);
      m.source_ises.insert(m.source_ises.end(), v.source_ises.begin(), v.source_ises.end());
      m.nominal = m.nominal && v.nominal;
    }
    m.pose.position_W /= static_cast<double>(group.size());
    m.pose.yaw = std::atan2(s, c);
    m.direction_W = dir.normalized();
    std::sort(m.source_ises.begin(), m.source_ises.end());
    m.source_ises.erase(std::unique(m.source_ises.begin(), m.source_ises.end()),
                        m.source_ises.end());
    bool ok = map.isPoseFree(m.pose.position_W);
    for (std::uint32_t ise : m.source_ises) {
      if (!ok) break;
      ok = ise < ises.size() && poseSees(map, m.pose, ises[ise], config);
    }
    if (ok) {
      out.push_back(std::move(m));
    } else {
      for (std::size_t j : group) out.push_back(viewpoints[j]);
    }
  }
  return out;
}

}  // namespace gs::planner
