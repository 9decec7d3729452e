// The checks of a MissionPlannerConfig (declared in mission_planner.h): each error names the
// field.
#include <cmath>
#include <string>

#include "gs/planner/mission_planner.h"

namespace gs::planner {

Status validate(const MissionPlannerConfig& c) {
  auto bad = [](const std::string& what) {
    return Status::error(ErrorCode::kBadArgument, "planner: " + what);
  };
  if (c.algorithm != "tsga" && c.algorithm != "nnb")
    return bad("algorithm must be tsga or nnb, not '" + c.algorithm + "'");
  if (c.first_cluster != "best" && c.first_cluster != "tour")
    return bad("first_cluster must be best or tour, not '" + c.first_cluster + "'");
  if (!(c.viewpoints.frontier_shift >= 0.0 && c.viewpoints.frontier_shift < 1.0))
    return bad("frontier_shift must be in [0, 1)");
  if (c.min_member_ises < 1) return bad("min_member_ises must be >= 1");
  if (c.max_unposed_explorations < 0) return bad("max_unposed_explorations must be >= 0");
  if (!(c.replan.replan_fraction > 0.0 && c.replan.replan_fraction <= 1.0))
    return bad("replan_fraction must be in (0, 1]");
  if (!(std::isfinite(c.lambda_tc) && c.lambda_tc >= 0.0) ||
      !(std::isfinite(c.lambda_ic) && c.lambda_ic >= 0.0))
    return bad("lambda_tc and lambda_ic must be finite and >= 0");
  if (!(std::isfinite(c.map_view.collision_radius) && c.map_view.collision_radius >= 0.0))
    return bad("collision_radius must be finite and >= 0");
  if (Status s = validate(c.viewpoints); !s.ok()) return s;
  return validate(c.clustering);
}

}  // namespace gs::planner
