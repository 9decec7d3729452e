// Volumetric frontiers: where a fleet that has seen no surface yet goes next (issue 22).
// The paper's planner is driven by ISEs, which exist only once some surface is mapped; a fleet
// started beyond its camera's range of the structure would otherwise have nothing to do and
// end "complete" with an empty map. A frontier voxel is a known-empty voxel inside the bounds
// with an unknown 6-neighbour inside the bounds (Yamauchi's frontiers, in 3D); frontier
// voxels are grouped into cells and each cell gives one target pose in known free space from
// which the camera looks into the unknown beyond it.
#pragma once

#include <cstddef>
#include <vector>

#include "gs/mapping/hit_layer.h"
#include "gs/mapping/tsdf_layer.h"
#include "gs/planner/common.h"
#include "gs/planner/map_view.h"

namespace gs::planner {

struct FrontierConfig {
  double cell_size = 2.0;  // [m] frontier voxels are grouped in cubes of this side
  // [m] targets stand back from their cell's frontier along the direction to the unknown, at
  // the first of these distances beyond the UAV's clearance where the pose is free.
  double standoff_step = 0.5;
  double max_standoff = 4.0;   // [m] beyond it the camera would see little of the unknown
  std::size_t min_voxels = 3;  // cells with fewer frontier voxels give no target (noise)
};

struct FrontierTarget {
  Pose4 pose;              // free pose, yaw towards the unknown (horizontal part)
  mapping::Index3 cell;    // the frontier cell (floor(p / cell_size))
  std::size_t voxels = 0;  // frontier voxels in the cell
};

// True when the map holds any surface: a known occupied TSDF voxel, or (hits given) a voxel
// with hit evidence. Stops at the first one found.
bool surfaceSeen(const mapping::TsdfLayer& layer, const mapping::HitLayer* hits = nullptr);

// Targets for every frontier cell that has a free pose, sorted by cell index (deterministic).
// `view` decides pose validity (PlannerMap::isPoseFree); `clearance` [m] is how far from the
// unknown a pose must be (the view's collision rule), the first standoff tried.
std::vector<FrontierTarget> frontierTargets(const mapping::TsdfLayer& layer, const PlannerMap& view,
                                            double clearance, const FrontierConfig& config = {});

}  // namespace gs::planner
