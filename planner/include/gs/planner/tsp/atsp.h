#pragma once
// Asymmetric problems solved through the 2n-node Jonker–Volgenant transform and the symmetric
// local search: closed ATSP tours, min-cost open paths from a fixed start with a free end
// (intra-cluster paths) and the max-utility open path (the paper's maxATSP).

#include <optional>
#include <span>
#include <vector>

#include "gs/planner/tsp/cost_matrix.h"
#include "gs/planner/tsp/local_search.h"

namespace gs::planner::tsp {

// City cycle [i, j, k, ...] -> 2n-node tour [i, n+i, j, n+j, ...].
std::vector<int> encodeJonkerVolgenant(std::span<const int> cycle, int n);
// The inverse, whichever way round the tour is read; nullopt if some city is not next to its
// twin (the tour used a penalty edge).
std::optional<std::vector<int>> decodeJonkerVolgenant(std::span<const int> tour, int n);

double cycleCost(const CostMatrix& costs, std::span<const int> cycle);
double pathCost(const CostMatrix& costs, std::span<const int> path);
// Greedy open path from `start` over all nodes (finite arcs preferred).
std::vector<int> nearestNeighbourPath(const CostMatrix& costs, int start);

struct AtspResult {
  std::vector<int> order;  // cycle over all cities
  double cost = 0.0;
  bool feasible = true;  // false if every tour found needs a forbidden (+inf) arc
};
// `active_cities` (warm start): only these cities and their twins start with their don't-look
// bit cleared.
AtspResult solveAtsp(const CostMatrix& costs, const SolverConfig& config,
                     std::span<const int> initial_cycle = {},
                     std::span<const int> active_cities = {});

struct PathResult {
  std::vector<int> order;  // order[0] == start, every node once, free end
  double cost = 0.0;
  bool feasible = true;
};
// Min-cost Hamiltonian path from `start` ending anywhere: a dummy node d with c(x, d) = 0,
// c(d, start) = 0 and every other arc into start or out of d forbidden closes the path into
// an ATSP cycle. `initial_path` must begin with start and cover every node.
PathResult solveOpenPath(const CostMatrix& costs, int start, const SolverConfig& config,
                         std::span<const int> initial_path = {}, std::span<const int> active = {});

struct UtilityPathResult {
  std::vector<int> order;  // order[0] == start
  double utility = 0.0;    // sum of utility(order[i], order[i+1])
};
// maxATSP: the open path from `start` maximising the summed utility of consecutive pairs.
// Every path has the same number of arcs, so costs c = F - f with F = max f turn it into the
// min-cost open path without changing the optimum. Utilities must be finite.
UtilityPathResult solveMaxUtilityPath(const CostMatrix& utility, int start,
                                      const SolverConfig& config,
                                      std::span<const int> initial_path = {},
                                      std::span<const int> active = {});
double pathUtility(const CostMatrix& utility, std::span<const int> path);

}  // namespace gs::planner::tsp
