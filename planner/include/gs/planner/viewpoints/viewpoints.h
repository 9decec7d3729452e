// Viewpoint generation and aggregation (paper IV-B).
//
// Each ISE v gets one camera pose at v + δ_pose·n_v/|n_v|, yawed to face v (the camera is
// horizontal: 4-DoF UAV); optionally (frontier_shift, not in the paper) moved along the surface
// towards its unknown part and aimed past v. A pose is kept only if the UAV may be there
// (PlannerMap::isPoseFree: known free space with collision-radius clearance, in bounds, above the
// minimum altitude), v is inside the vertical FOV, and the line of sight to v is not blocked by
// occupied voxels. When the nominal pose fails, alternatives are tried in order of increasing
// deviation: other distances within the camera range, then the direction tilted by growing angles
// around n_v, and for near-vertical n_v (floors, roofs) the direction flattened to the steepest
// elevation the vertical FOV allows (a horizontal camera cannot look straight down). An ISE with no
// valid pose joins C_rem (reported, not chased). Nearby poses with near-parallel directions are
// then merged.
#pragma once

#include "gs/mapping/types.h"
#include "gs/planner/camera_model.h"
#include "gs/planner/common.h"
#include "gs/planner/map_view.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace gs::planner {

// One ISE as the planner sees it.
struct IseInput {
  mapping::GlobalVoxelIndex voxel{0, 0, 0};
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();  // voxel centre
  Eigen::Vector3d n_v = Eigen::Vector3d::Zero();         // paper IV-B, not normalised
  // Unit, along the surface towards its unknown part (mapping::iseFrontierDirection); zero
  // when not computed or none stands out. Used only when ViewpointConfig::frontier_shift > 0.
  Eigen::Vector3d frontier_W = Eigen::Vector3d::Zero();
};

struct Viewpoint {
  Pose4 pose;
  Eigen::Vector3d direction_W = Eigen::Vector3d::UnitX();  // unit, from the ISE(s) to the pose
  std::vector<std::uint32_t> source_ises;                  // indices into the ISE input, sorted
  bool nominal = true;  // false when an alternative distance/direction was needed
};

struct ViewpointConfig {
  double delta_pose = 4.7;  // [m] Table I (scenario 1)
  CameraModel camera;
  double fov_margin_deg = 2.0;  // keep the ISE this far inside the image border
  // Aim past the ISE along its frontier direction (made perpendicular to the line of sight) by
  // this fraction of the image's half-height at the pose's distance (0 = the paper: the frame
  // is centred on its ISE, so half of it re-sees the surface already mapped). Each candidate
  // pose is tried shifted first, then centred; a shifted pose must still be free and see its
  // ISE inside the FOV margin.
  double frontier_shift = 0.0;  // in [0, 1)
  // Alternatives when the nominal pose is invalid.
  std::vector<double> distance_factors = {0.8, 1.25, 0.6, 1.5};  // × δ_pose, clipped to range
  std::vector<double> tilt_angles_deg = {15.0, 30.0, 45.0};      // away from n_v
  int tilt_azimuths = 8;                                         // directions per tilt angle
  // Aggregation (ε, θ).
  double merge_distance = 0.5;    // [m] ε
  double merge_angle_deg = 20.0;  // θ: merge when n_j·n_k >= cos θ
};

struct ViewpointResult {
  Status status;
  std::vector<Viewpoint> viewpoints;       // one per reachable ISE, in input order
  std::vector<std::uint32_t> unreachable;  // C_rem: indices into the ISE input
  std::size_t alternatives_used = 0;
};

// Validates the config (camera valid, delta_pose > 0, angles and frontier_shift in range).
Status validate(const ViewpointConfig& config);

// n_v of length zero (fully surrounded voxel) or non-finite input makes the ISE unreachable, not
// an error. Parallel over ISEs with parallel_for.
ViewpointResult generateViewpoints(const PlannerMap& map, std::span<const IseInput> ises,
                                   const ViewpointConfig& config,
                                   const ParallelFor& parallel_for = {});

// Merges poses closer than ε whose directions satisfy n_j·n_k >= cos θ. Greedy and
// deterministic: viewpoints are visited in input order; each unmerged one seeds a group of all
// still-unmerged viewpoints satisfying both conditions with the seed; the group becomes one
// viewpoint at the mean position, the circular mean yaw and the normalised mean direction, its
// source ISEs the union. The signed dot product is used (the paper writes |n_j·n_k|): two poses
// looking in opposite directions cannot share one camera yaw, so they are never merged. A merged
// pose is kept only if it is still valid (free; every source ISE in the vertical FOV and in
// sight); otherwise the group's members are kept unmerged.
std::vector<Viewpoint> aggregateViewpoints(const PlannerMap& map, std::span<const IseInput> ises,
                                           std::span<const Viewpoint> viewpoints,
                                           const ViewpointConfig& config);

// [m] The farthest a pose generateViewpoints tries for an ISE can be from it (the longest
// candidate distance, with the frontier shift across the line of sight): its answer for an
// ISE depends on the map only within this plus the map's changeReach().
double viewpointReach(const ViewpointConfig& config);

// Yaw that makes a horizontal camera at p_W face target_W.
double yawFacing(const Eigen::Vector3d& p_W, const Eigen::Vector3d& target_W);

}  // namespace gs::planner
