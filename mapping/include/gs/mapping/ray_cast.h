// Voxel ray traversal (Amanatides & Woo 1987) over a TsdfLayer.
#pragma once

#include "gs/mapping/tsdf_layer.h"
#include "gs/mapping/types.h"

namespace gs::mapping {

struct RayHit {
  bool hit = false;                 // an occupied voxel (or unknown, if asked) was met
  GlobalVoxelIndex voxel{0, 0, 0};  // first such voxel
  double distance = 0.0;            // ray parameter [m] where the ray enters that voxel
  VoxelState state = VoxelState::kUnknown;
};

struct RayCastOptions {
  bool stop_at_unknown = false;  // also stop at unknown voxels (gain is blocked only by
                                 // occupied voxels per the paper, so off by default)
};

// Walks the voxels from `from_W` towards `to_W` (inclusive of both end voxels) and reports the
// first blocking voxel.
RayHit castRay(const TsdfLayer& layer, const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
               const RayCastOptions& options = {});

// Generic traversal of a regular grid of cell size `cell` from a to b: calls
// visit(const Index3& cell_index, double t_enter, double t_exit) with t in metres along the
// segment, in order, until it returns false or the segment ends.
template <typename Visit>
void traverseGrid(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double cell, Visit&& visit);

}  // namespace gs::mapping

#include "gs/mapping/ray_cast_impl.h"
