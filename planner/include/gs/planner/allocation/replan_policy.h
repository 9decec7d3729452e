#pragma once
// When to replan (paper, end of IV-C): a UAV's plan is redone once at least `replan_fraction`
// of the ISEs it was scheduled to see are done (scanned, or no longer ISEs); a UAV that has
// finished its path is idle and gets new clusters from those no other UAV holds, while the
// others keep flying. The mission is complete when no reachable ISE is left.

#include <span>
#include <vector>

namespace gs::planner::allocation {

struct ReplanConfig {
  double replan_fraction = 0.5;  // in (0, 1]
};

struct PlanProgress {
  int scheduled_ises = 0;      // ISEs the current plan was computed to see
  int completed_ises = 0;      // of those, how many are done
  bool path_finished = false;  // the UAV reached the end of its path
  bool has_plan = true;        // false before the first plan
};

enum class ReplanAction {
  kKeep,        // keep flying the current plan
  kReplan,      // recompute this UAV's plan (enough of its ISEs are done)
  kAssignIdle,  // idle: give it clusters no other UAV holds
};

class ReplanPolicy {
 public:
  // Throws std::invalid_argument unless 0 < replan_fraction <= 1.
  explicit ReplanPolicy(ReplanConfig config = {});

  // Throws std::invalid_argument on negative counts or completed > scheduled.
  ReplanAction decide(const PlanProgress& progress) const;

  // Clusters an idle UAV `uav` must not take: every cluster held by another UAV.
  // `holdings[k]` lists the clusters UAV k's current plan still has to visit.
  static std::vector<int> heldByOthers(std::span<const std::vector<int>> holdings, int uav);

  static bool missionComplete(int reachable_ises) { return reachable_ises <= 0; }

  const ReplanConfig& config() const { return config_; }

 private:
  ReplanConfig config_;
};

}  // namespace gs::planner::allocation
