#pragma once
// Visibility pruning of ground-truth samples: which sample sides a UAV camera could see from a
// collision-free position it can reach inside the bounds.

#include <vector>

#include "gs/sim/eval.h"
#include "gs/sim/raycast_scene.h"

namespace gs::sim::detail {

struct VisibilityParams {
  Eigen::AlignedBox3f bounds;
  float cell = 0.25f;
  float collision_radius = 1.f;
  float min_range = 1.f, max_range = 8.f;
  float max_elevation_rad = 0.5236f;
  int directions = 64;
  int threads = 1;
};

// Visible sample sides, each with its normal oriented toward the side seen.
protocol::Result<std::vector<EvalSample>> visibleSides(const RaycastScene& gt,
                                                       const std::vector<SurfacePoint>& points,
                                                       const VisibilityParams& params);

}  // namespace gs::sim::detail
