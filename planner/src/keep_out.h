// Keep-outs (mission_planner.h, KeepOut) as the roadmap's sphere obstacles for one UAV.
// Internal to the planner.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gs/planner/mission_planner.h"
#include "gs/planner/roadmap/roadmap.h"

namespace gs::planner {

struct KeepOutSpheres {
  std::vector<SphereObstacle> spheres;
  std::vector<char> lasting;  // per sphere: KeepOut::lasting

  bool empty() const { return spheres.empty(); }
  // Index of the first sphere that `p_W` lies inside, -1 if none.
  int containing(const Eigen::Vector3d& p_W) const;
  // Index of the first sphere a leg of the polyline passes inside, -1 if none.
  int crossedBy(std::span<const Eigen::Vector3d> polyline_W) const;
};

// The keep-outs of the UAVs other than `self`, for a plan starting at start_W. A sphere the
// start already lies in shrinks to just inside the start's distance (it may leave, not come
// closer); one whose centre it stands on is dropped.
KeepOutSpheres keepOutSpheresFor(std::span<const KeepOut> keep_out, uint32_t self,
                                 const Eigen::Vector3d& start_W);

}  // namespace gs::planner
