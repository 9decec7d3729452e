#include "gs/planner/allocation/tsga_allocator.h"

#include <algorithm>
#include <numeric>

#include "gs/planner/tsp/atsp.h"

namespace gs::planner::allocation {
namespace {

// f for every (node, cluster) pair, computed once: the solver reads each entry many times.
class UtilityTable {
 public:
  explicit UtilityTable(const ClusterGraph& g)
      : m_(g.num_clusters),
        f_(static_cast<std::size_t>(g.numNodes()) * static_cast<std::size_t>(g.num_clusters)) {
    for (int from = 0; from < g.numNodes(); ++from)
      for (int to = 0; to < m_; ++to) f_[index(from, to)] = from == to ? 0.0 : g.utility(from, to);
  }
  double operator()(int from, int to) const { return f_[index(from, to)]; }

 private:
  std::size_t index(int from, int to) const {
    return static_cast<std::size_t>(from) * static_cast<std::size_t>(m_) +
           static_cast<std::size_t>(to);
  }
  int m_;
  std::vector<double> f_;
};

struct UavTour {
  int uav = 0;
  int node = 0;               // the UAV's start node in the graph
  std::vector<int> clusters;  // visiting order
  double utility = 0.0;       // p^k
};

class TsgaRun {
 public:
  TsgaRun(const UtilityTable& table, const TsgaConfig& config) : f_(table), cfg_(config) {}

  // maxATSP(U^k ∪ v), warm-started by cheapest insertion of v into U^k's tour.
  UavTour withCluster(const UavTour& tour, int v, int kicks) {
    std::vector<int> nodes{tour.node};
    nodes.insert(nodes.end(), tour.clusters.begin(), tour.clusters.end());
    nodes.push_back(v);
    const tsp::CostMatrix u = localUtilities(nodes);
    const int m = static_cast<int>(tour.clusters.size());
    const int added = m + 1;
    int best_j = 0;
    double best_delta = -1.0;
    for (int j = 0; j <= m; ++j) {
      const double delta = u(j, added) + (j < m ? u(added, j + 1) - u(j, j + 1) : 0.0);
      if (delta > best_delta) best_delta = delta, best_j = j;
    }
    std::vector<int> initial(static_cast<std::size_t>(best_j) + 1);
    std::iota(initial.begin(), initial.end(), 0);
    initial.push_back(added);
    for (int j = best_j + 1; j <= m; ++j) initial.push_back(j);
    std::vector<int> active{added, best_j};
    if (best_j < m) active.push_back(best_j + 1);
    return solve(tour, nodes, u, initial, active, kicks);
  }

  // Full solve of the tour's cluster set from its current order (and, when `cold`, also from a
  // fresh nearest-neighbour start), keeping the best.
  void refine(UavTour& tour, int kicks, bool cold) {
    if (tour.clusters.size() < 2) return;
    const std::uint64_t first = reserveSolves(cold ? 2 : 1);
    refineWith(tour, kicks, cold, first);
  }

  // The last, longer solves of every tour, concurrently: the solves' seeds are taken in the
  // order a serial run takes them, so the result does not depend on the threads.
  void refineAll(std::vector<UavTour>& tours, int kicks, const ParallelFor& parallel_for) {
    std::vector<std::uint64_t> first(tours.size(), 0);
    for (std::size_t k = 0; k < tours.size(); ++k)
      if (tours[k].clusters.size() >= 2) first[k] = reserveSolves(2);
    runParallel(parallel_for, tours.size(), [&](std::size_t k) {
      if (tours[k].clusters.size() >= 2) refineWith(tours[k], kicks, true, first[k]);
    });
  }

 private:
  tsp::CostMatrix localUtilities(const std::vector<int>& nodes) const {
    const int n = static_cast<int>(nodes.size());
    tsp::CostMatrix u(n, 0.0);
    for (int a = 0; a < n; ++a)
      for (int b = 1; b < n; ++b)
        if (a != b)
          u(a, b) = f_(nodes[static_cast<std::size_t>(a)], nodes[static_cast<std::size_t>(b)]);
    return u;
  }

  // Numbers the next `count` solves (their seeds); returns the first number.
  std::uint64_t reserveSolves(std::uint64_t count) {
    const std::uint64_t first = solves_ + 1;
    solves_ += count;
    return first;
  }

  void refineWith(UavTour& tour, int kicks, bool cold, std::uint64_t first_solve) const {
    std::vector<int> nodes{tour.node};
    nodes.insert(nodes.end(), tour.clusters.begin(), tour.clusters.end());
    const tsp::CostMatrix u = localUtilities(nodes);
    std::vector<int> initial(nodes.size());
    std::iota(initial.begin(), initial.end(), 0);
    // Only the kicks' endpoints start active: the tour is already a local optimum, and waking
    // every node would build every neighbour list.
    const std::vector<int> quiet{0};
    UavTour best = solveNumbered(tour, nodes, u, initial, cold ? std::span<const int>{} : quiet,
                                 kicks, first_solve);
    if (cold) {
      UavTour fresh = solveNumbered(tour, nodes, u, {}, {}, kicks, first_solve + 1);
      if (fresh.utility > best.utility) best = std::move(fresh);
    }
    if (best.utility > tour.utility) tour = std::move(best);
  }

  UavTour solve(const UavTour& base, const std::vector<int>& nodes, const tsp::CostMatrix& u,
                std::span<const int> initial, std::span<const int> active, int kicks) {
    return solveNumbered(base, nodes, u, initial, active, kicks, reserveSolves(1));
  }

  UavTour solveNumbered(const UavTour& base, const std::vector<int>& nodes,
                        const tsp::CostMatrix& u, std::span<const int> initial,
                        std::span<const int> active, int kicks, std::uint64_t number) const {
    tsp::SolverConfig sc;
    sc.max_kicks = kicks;
    sc.neighbours = cfg_.neighbours;
    sc.seed = cfg_.seed + 0x9e37 * number;
    const tsp::UtilityPathResult r = tsp::solveMaxUtilityPath(u, 0, sc, initial, active);
    UavTour out{base.uav, base.node, {}, r.utility};
    for (std::size_t i = 1; i < r.order.size(); ++i)
      out.clusters.push_back(nodes[static_cast<std::size_t>(r.order[i])]);
    return out;
  }

  const UtilityTable& f_;
  const TsgaConfig& cfg_;
  std::uint64_t solves_ = 0;
};

}  // namespace

Allocation TsgaAllocator::allocate(const ClusterGraph& graph, std::span<const int> uavs,
                                   std::span<const int> excluded) const {
  const std::vector<char> available = checkAllocationRequest(graph, uavs, excluded);
  const UtilityTable table(graph);
  TsgaRun run(table, config_);
  std::vector<UavTour> tours;
  for (int k : uavs) tours.push_back({k, graph.uavNode(k), {}, 0.0});

  std::vector<int> order;
  for (int v = 0; v < graph.num_clusters; ++v)
    if (available[static_cast<std::size_t>(v)]) order.push_back(v);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return graph.gain[static_cast<std::size_t>(a)] > graph.gain[static_cast<std::size_t>(b)];
  });

  if (!tours.empty()) {
    for (int v : order) {
      std::size_t best_k = 0;
      double best_gain = 0.0;
      UavTour best_tour;
      for (std::size_t k = 0; k < tours.size(); ++k) {
        UavTour candidate = run.withCluster(tours[k], v, config_.candidate_kicks);
        const double marginal = candidate.utility - tours[k].utility;
        if (k == 0 || marginal > best_gain) {
          best_k = k;
          best_gain = marginal;
          best_tour = std::move(candidate);
        }
      }
      tours[best_k] = std::move(best_tour);
      if (config_.commit_kicks > 0) run.refine(tours[best_k], config_.commit_kicks, false);
    }
    run.refineAll(tours, config_.final_kicks, config_.parallel_for);
  }

  Allocation out;
  for (UavTour& t : tours) out.assignments.push_back({t.uav, std::move(t.clusters), t.utility});
  return out;
}

}  // namespace gs::planner::allocation
