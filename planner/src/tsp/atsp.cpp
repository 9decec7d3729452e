#include "gs/planner/tsp/atsp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace gs::planner::tsp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void checkNodeSet(std::span<const int> order, int n, const char* what) {
  if (static_cast<int>(order.size()) != n)
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(n) +
                                " nodes, got " + std::to_string(order.size()));
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  for (int v : order) {
    if (v < 0 || v >= n || seen[static_cast<std::size_t>(v)])
      throw std::invalid_argument(std::string(what) + ": not a permutation of the nodes");
    seen[static_cast<std::size_t>(v)] = 1;
  }
}

}  // namespace

std::vector<int> encodeJonkerVolgenant(std::span<const int> cycle, int n) {
  checkNodeSet(cycle, n, "encodeJonkerVolgenant");
  std::vector<int> tour;
  tour.reserve(2 * cycle.size());
  for (int v : cycle) {
    tour.push_back(v);
    tour.push_back(n + v);
  }
  return tour;
}

std::optional<std::vector<int>> decodeJonkerVolgenant(std::span<const int> tour, int n) {
  const int m = 2 * n;
  if (static_cast<int>(tour.size()) != m) return std::nullopt;
  if (n == 0) return std::vector<int>{};
  std::vector<int> pos(static_cast<std::size_t>(m), -1);
  for (int i = 0; i < m; ++i) {
    const int v = tour[static_cast<std::size_t>(i)];
    if (v < 0 || v >= m || pos[static_cast<std::size_t>(v)] >= 0) return std::nullopt;
    pos[static_cast<std::size_t>(v)] = i;
  }
  auto at = [&](int i) { return tour[static_cast<std::size_t>(((i % m) + m) % m)]; };
  const int p0 = pos[0];
  // Reading direction: the one in which each city is followed by its own twin.
  const int dir = at(p0 + 1) == n ? 1 : (at(p0 - 1) == n ? -1 : 0);
  if (dir == 0) return std::nullopt;
  std::vector<int> cycle;
  cycle.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const int city = at(p0 + dir * 2 * k);
    const int twin = at(p0 + dir * (2 * k + 1));
    if (city >= n || twin != city + n) return std::nullopt;
    cycle.push_back(city);
  }
  return cycle;
}

double cycleCost(const CostMatrix& costs, std::span<const int> cycle) {
  double sum = 0.0;
  for (std::size_t i = 0; i < cycle.size(); ++i)
    sum += costs(cycle[i], cycle[(i + 1) % cycle.size()]);
  return cycle.size() < 2 ? 0.0 : sum;
}

double pathCost(const CostMatrix& costs, std::span<const int> path) {
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) sum += costs(path[i], path[i + 1]);
  return sum;
}

double pathUtility(const CostMatrix& utility, std::span<const int> path) {
  return pathCost(utility, path);
}

std::vector<int> nearestNeighbourPath(const CostMatrix& costs, int start) {
  const int n = costs.size();
  if (start < 0 || start >= n) throw std::invalid_argument("nearestNeighbourPath: bad start");
  std::vector<char> used(static_cast<std::size_t>(n), 0);
  std::vector<int> path{start};
  used[static_cast<std::size_t>(start)] = 1;
  for (int step = 1; step < n; ++step) {
    const int cur = path.back();
    int best = -1;
    for (int j = 0; j < n; ++j)
      if (!used[static_cast<std::size_t>(j)] && (best < 0 || costs(cur, j) < costs(cur, best)))
        best = j;
    used[static_cast<std::size_t>(best)] = 1;
    path.push_back(best);
  }
  return path;
}

AtspResult solveAtsp(const CostMatrix& costs, const SolverConfig& config,
                     std::span<const int> initial_cycle, std::span<const int> active_cities) {
  const int n = costs.size();
  AtspResult result;
  if (!initial_cycle.empty()) {
    checkNodeSet(initial_cycle, n, "solveAtsp");
    result.order.assign(initial_cycle.begin(), initial_cycle.end());
  } else if (n > 0) {
    result.order = nearestNeighbourPath(costs, static_cast<int>(config.seed % n));
  }
  for (int v : active_cities)
    if (v < 0 || v >= n) throw std::invalid_argument("solveAtsp: active city out of range");
  if (n >= 3) {
    const SymmetricInstance instance = SymmetricInstance::jonkerVolgenant(costs);
    const std::vector<int> start = encodeJonkerVolgenant(result.order, n);
    std::vector<int> active;
    for (int v : active_cities) {
      active.push_back(v);
      active.push_back(n + v);
    }
    const Tour tour = solveSymmetric(instance, config, start, active);
    // Starting feasible, the search never keeps a penalty edge, so decoding cannot fail; if
    // it ever did the start cycle is still a valid answer.
    if (auto cycle = decodeJonkerVolgenant(tour.order, n)) result.order = std::move(*cycle);
  }
  result.cost = cycleCost(costs, result.order);
  result.feasible = std::isfinite(result.cost);
  return result;
}

namespace {

// Shared by the open-path solvers: closes the path with a dummy node (see atsp.h) around the
// arc costs `cost(i, j)`, built in one pass so that callers do not copy their matrix first.
template <class Cost>
PathResult openPath(int n, Cost&& cost, int start, const SolverConfig& config,
                    std::span<const int> initial_path, std::span<const int> active) {
  if (start < 0 || start >= n) throw std::invalid_argument("solveOpenPath: start out of range");
  std::vector<int> path;
  if (!initial_path.empty()) {
    checkNodeSet(initial_path, n, "solveOpenPath");
    if (initial_path.front() != start)
      throw std::invalid_argument("solveOpenPath: initial path must begin at start");
    path.assign(initial_path.begin(), initial_path.end());
  }
  const int dummy = n;
  CostMatrix closed(n + 1, kInf);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j)
      if (j != start) closed(i, j) = i == j ? 0.0 : cost(i, j);
    closed(i, dummy) = 0.0;
  }
  closed(dummy, start) = 0.0;
  closed(dummy, dummy) = 0.0;
  if (path.empty()) {
    std::vector<char> used(static_cast<std::size_t>(n), 0);
    path.push_back(start);
    used[static_cast<std::size_t>(start)] = 1;
    for (int step = 1; step < n; ++step) {
      int best = -1;
      for (int j = 0; j < n; ++j)
        if (!used[static_cast<std::size_t>(j)] &&
            (best < 0 || cost(path.back(), j) < cost(path.back(), best)))
          best = j;
      used[static_cast<std::size_t>(best)] = 1;
      path.push_back(best);
    }
  }
  PathResult result;
  if (n >= 3) {
    std::vector<int> cycle = path;
    cycle.push_back(dummy);
    const AtspResult solved = solveAtsp(closed, config, cycle, active);
    if (solved.feasible) {
      const auto it = std::find(solved.order.begin(), solved.order.end(), start);
      std::vector<int> rotated(it, solved.order.end());
      rotated.insert(rotated.end(), solved.order.begin(), it);
      if (rotated.back() == dummy) {
        rotated.pop_back();
        path = std::move(rotated);
      }
    }
  }
  result.order = std::move(path);
  result.cost = 0.0;
  for (std::size_t i = 0; i + 1 < result.order.size(); ++i)
    result.cost += cost(result.order[i], result.order[i + 1]);
  result.feasible = std::isfinite(result.cost);
  return result;
}

}  // namespace

PathResult solveOpenPath(const CostMatrix& costs, int start, const SolverConfig& config,
                         std::span<const int> initial_path, std::span<const int> active) {
  return openPath(
      costs.size(), [&](int i, int j) { return costs(i, j); }, start, config, initial_path, active);
}

UtilityPathResult solveMaxUtilityPath(const CostMatrix& utility, int start,
                                      const SolverConfig& config, std::span<const int> initial_path,
                                      std::span<const int> active) {
  const int n = utility.size();
  double top = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double f = utility(i, j);
      if (i == j) continue;
      if (!std::isfinite(f))
        throw std::invalid_argument("solveMaxUtilityPath: utilities must be finite");
      top = std::max(top, f);
    }
  const PathResult path = openPath(
      n, [&](int i, int j) { return top - utility(i, j); }, start, config, initial_path, active);
  UtilityPathResult result;
  result.order = path.order;
  result.utility = pathUtility(utility, result.order);
  return result;
}

}  // namespace gs::planner::tsp
