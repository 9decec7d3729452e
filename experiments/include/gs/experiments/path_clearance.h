#pragma once
// How close the flown paths came to the ground truth: gsd records every UAV's pose as it flies
// (OUT/paths.csv: a "uav,t,x,y,z,yaw" header, one row per sample), and `mission run` measures
// each sample's distance to the true surface and whether a UAV passed through it between two
// samples. Cautious navigation keeps the collision radius from everything not known to be free,
// so its closest approach is about the radius; optimistic navigation (uav.unknown_clearance: 0)
// may fly into surface nobody has seen, and this is where that shows.

#include <Eigen/Core>
#include <iosfwd>
#include <limits>
#include <span>
#include <vector>

#include "gs/protocol/result.h"
#include "gs/sim/raycast_scene.h"

namespace gs::experiments {

struct PathSample {
  int uav = 0;
  double t_s = 0.0;
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();
};

// Rows need a UAV index in [0, 1000), a finite t >= 0 not going backwards for that UAV, and a
// finite position and yaw; the error names the line. Header only is a valid, empty path set.
protocol::Result<std::vector<PathSample>> parsePaths(std::istream& csv);

struct PathClearance {
  std::size_t samples = 0;
  double min_clearance_m = std::numeric_limits<double>::infinity();  // inf: nothing in reach
  int min_uav = -1;  // where and when the closest approach was
  double min_t_s = 0.0;
  Eigen::Vector3d min_position_W = Eigen::Vector3d::Zero();
  // Sim time spent closer to the surface than `radius`, summed over UAVs (each sample stands
  // for the time to the next one of its UAV).
  double time_within_radius_s = 0.0;
  // Legs between consecutive samples of one UAV that cut the surface: a collision.
  std::size_t surface_crossings = 0;
  // The earliest crossing: its UAV (-1: none), when and where the leg met the surface.
  int first_crossing_uav = -1;
  double first_crossing_t_s = 0.0;
  Eigen::Vector3d first_crossing_W = Eigen::Vector3d::Zero();
};

// Distances are searched up to `search_m` (farther counts as "nothing in reach").
PathClearance pathClearance(const sim::RaycastScene& ground_truth,
                            std::span<const PathSample> samples, double radius,
                            double search_m = 20.0);

// The smallest distance between two UAVs' centres at the same sim time. Each UAV's path is
// its samples joined linearly in time; before its first sample a UAV is at its first
// position, after its last at its last. Between consecutive sample times of a pair both move
// linearly, so the minimum is exact (at a sample time or inside an interval), whatever the
// sample rates. Ties keep the lowest pair (a, b), then the earliest time.
struct PathSeparation {
  double min_separation_m = std::numeric_limits<double>::infinity();  // inf: < 2 UAVs
  int uav_a = -1, uav_b = -1;                                         // a < b
  double t_s = 0.0;
  Eigen::Vector3d position_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_b = Eigen::Vector3d::Zero();
};

PathSeparation pathSeparation(std::span<const PathSample> samples);

}  // namespace gs::experiments
