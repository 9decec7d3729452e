#pragma once
// Iterated local search for the symmetric TSP: 2-opt, Or-opt (segments of 1..3 nodes in both
// orientations) and the sequential or-3opt move (segment exchange: needs no reversal, which is
// what makes the 2n-node ATSP transform searchable) on nearest-k neighbour lists built lazily,
// with don't-look bits (a FIFO of active nodes), restarted by segment-local double-bridge
// kicks. Not Lin–Kernighan: no variable-depth k-opt chains. Deterministic for a given seed and
// kick budget; a time limit, when set, makes the result depend on machine speed. Gaps to
// published TSPLIB optima: docs/BENCHMARKS.md (bench_tsp).
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "gs/planner/tsp/cost_matrix.h"

namespace gs::planner::tsp {

// A symmetric instance, either a dense symmetric matrix or a view of an n-city ATSP as the
// 2n-node Jonker–Volgenant transform: city i keeps index i, its twin i' is n + i, the edge
// i–i' is forced by the cost -penalty, edges within one side (and forbidden ATSP arcs) cost
// +penalty, and c(i', j) = atsp(i, j). Local search started from a feasible tour never breaks
// a forced edge because the penalty exceeds any gain a tour of finite arcs can offer.
class SymmetricInstance {
 public:
  // Throws std::invalid_argument if `costs` is not symmetric or holds NaN/infinity.
  static SymmetricInstance dense(CostMatrix costs);
  // Keeps a pointer to `atsp`: it must outlive the instance. +inf entries are forbidden arcs.
  static SymmetricInstance jonkerVolgenant(const CostMatrix& atsp);

  int size() const { return size_; }
  bool isTransform() const { return atsp_ != nullptr; }
  int atspSize() const { return atsp_ ? atsp_->size() : 0; }
  double penalty() const { return penalty_; }
  // Largest |cost| of a non-penalty edge: sets the improvement tolerance.
  double scale() const { return scale_; }

  double cost(int a, int b) const {
    if (atsp_ == nullptr) return dense_(a, b);
    const int n = atsp_->size();
    const bool twin_a = a >= n;
    if (twin_a == (b >= n)) return a == b ? 0.0 : penalty_;
    const int city = twin_a ? b : a;
    const int twin_of = (twin_a ? a : b) - n;
    if (city == twin_of) return -penalty_;
    const double c = (*atsp_)(twin_of, city);
    return std::isfinite(c) ? c : penalty_;
  }
  // Edges a double-bridge kick must not cut (the forced i–i' edges of the transform).
  bool isForced(int a, int b) const {
    if (atsp_ == nullptr) return false;
    const int n = atsp_->size();
    return a - b == n || b - a == n;
  }

 private:
  SymmetricInstance() = default;
  int size_ = 0;
  CostMatrix dense_;
  const CostMatrix* atsp_ = nullptr;
  double penalty_ = 0.0;
  double scale_ = 0.0;
};

struct SolverConfig {
  int neighbours = 10;        // candidate list length (nearest by cost)
  int max_kicks = 200;        // double-bridge perturbation rounds; 0 = local search only
  double time_limit_s = 0.0;  // wall-clock cap over the whole solve; 0 = none
  std::uint64_t seed = 1;     // drives the start node of the initial tour and the kicks
  bool use_or_opt = true;     // segment insertion, segments of 1..max_segment nodes
  int max_segment = 3;
  bool use_or3opt = true;  // sequential 3-opt segment exchange
  int kick_segment = 50;   // longest piece of a (local) double bridge
};

struct Tour {
  std::vector<int> order;  // a permutation of 0..n-1, read cyclically
  double cost = 0.0;
};

struct SolveStats {
  int kicks = 0;
  int accepted_kicks = 0;
  long moves = 0;
};

double tourCost(const SymmetricInstance& instance, std::span<const int> order);

// Nearest-neighbour tour from `start` (used when no initial tour is given).
std::vector<int> nearestNeighbourTour(const SymmetricInstance& instance, int start);

// Improves `initial` (or a nearest-neighbour tour from a seeded start node when empty). With
// `active` non-empty only those nodes start with their don't-look bit cleared: a warm start
// after a local change. Throws std::invalid_argument if `initial` is not a permutation.
Tour solveSymmetric(const SymmetricInstance& instance, const SolverConfig& config,
                    std::span<const int> initial = {}, std::span<const int> active = {},
                    SolveStats* stats = nullptr);

// The baseline the benchmark compares against: the same neighbour lists and don't-look bits,
// 2-opt moves only, no kicks.
Tour twoOptOnly(const SymmetricInstance& instance, std::span<const int> initial = {},
                int neighbours = 10);

}  // namespace gs::planner::tsp
