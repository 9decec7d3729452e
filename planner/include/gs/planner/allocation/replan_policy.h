#pragma once
// When to replan (paper, end of IV-C): a UAV's plan is redone once at least `replan_fraction`
// of the ISEs it was scheduled to see are done (scanned, or no longer ISEs); a UAV that has
// finished its path is idle and gets new work while the others keep flying (MissionPlanner
// leaves the ISEs they hold out of its round: clusters are recomputed every round, so holding
// is by ISE, not by cluster id). The mission is complete when no reachable ISE is left.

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

  const ReplanConfig& config() const { return config_; }

 private:
  ReplanConfig config_;
};

}  // namespace gs::planner::allocation
