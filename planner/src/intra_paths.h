// The open path a UAV flies through a cluster's members from the pose it enters at (paper IV-C,
// d(tau_l^m)): internal to gs_planner, used by MissionPlanner to weigh and expand clusters.
#pragma once

#include <cstdint>
#include <vector>

#include "gs/planner/mission_planner.h"
#include "gs/planner/tsp/atsp.h"

namespace gs::planner {

// Open paths through a cluster's covering members, per entry member, solved on demand: the
// cluster graph and the path expansion read the path from a link's entry pose alone, and the
// entries no link uses would be thrown away. Each entry's solve depends on nothing but the
// cluster and the seed, so solving fewer of them changes none of the others.
class IntraPaths {
 public:
  IntraPaths(const Cluster* cluster, const std::vector<std::vector<std::uint32_t>>* visible,
             uint64_t seed, int min_new_ises)
      : cluster_(cluster),
        visible_(visible),
        seed_(seed),
        min_new_ises_(min_new_ises),
        order_(cluster->viewpoints.size()),
        length_(cluster->viewpoints.size(), 0.0),
        solved_(cluster->viewpoints.size(), 0) {}

  const std::vector<int>& order(int entry) { return solve(entry), order_[entry]; }
  double length(int entry) { return solve(entry), length_[entry]; }

 private:
  void solve(int s) {
    if (solved_[s]) return;
    solved_[s] = 1;
    const Cluster& cluster = *cluster_;
    const int m = static_cast<int>(cluster.viewpoints.size());
    const std::vector<int> members = coveringMembers(cluster, *visible_, s, min_new_ises_);
    const int k = static_cast<int>(members.size());
    if (k == 1) {
      order_[s] = {s};
      return;
    }
    tsp::CostMatrix costs(k);
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k; ++j) {
        costs(i, j) =
            i == j ? 0.0
                   : cluster.member_distance[static_cast<size_t>(members[i]) * m + members[j]];
      }
    }
    tsp::SolverConfig sc;
    sc.seed = seed_;
    sc.max_kicks = k <= 3 ? 0 : 20;
    const auto r = tsp::solveOpenPath(costs, 0, sc);
    for (int i : r.order) order_[s].push_back(members[i]);
    length_[s] = r.feasible ? r.cost : kUnreachable;
  }

  const Cluster* cluster_ = nullptr;
  const std::vector<std::vector<std::uint32_t>>* visible_ = nullptr;
  uint64_t seed_ = 0;
  int min_new_ises_ = 1;
  std::vector<std::vector<int>> order_;  // per entry member: member indices, entry first
  std::vector<double> length_;           // per entry member
  std::vector<char> solved_;
};

}  // namespace gs::planner
