#include "gs/planner/allocation/replan_policy.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gs::planner::allocation {

ReplanPolicy::ReplanPolicy(ReplanConfig config) : config_(config) {
  if (!(config_.replan_fraction > 0.0 && config_.replan_fraction <= 1.0))
    throw std::invalid_argument("ReplanPolicy: replan_fraction must be in (0, 1]");
}

ReplanAction ReplanPolicy::decide(const PlanProgress& p) const {
  if (p.scheduled_ises < 0 || p.completed_ises < 0 || p.completed_ises > p.scheduled_ises)
    throw std::invalid_argument("ReplanPolicy: completed ISEs must be in [0, scheduled]");
  if (!p.has_plan || p.path_finished) return ReplanAction::kAssignIdle;
  if (p.scheduled_ises == 0) return ReplanAction::kReplan;  // nothing left worth flying for
  // Compared in integers where possible so that "exactly the fraction" fires: 5 of 10 at 0.5.
  const double needed = config_.replan_fraction * p.scheduled_ises;
  const double tolerance = 1e-9 * std::max(1.0, needed);
  return p.completed_ises + tolerance >= needed ? ReplanAction::kReplan : ReplanAction::kKeep;
}

}  // namespace gs::planner::allocation
