#pragma once
// Exact references for the solver tests: Held–Karp dynamic programming over subsets.

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "gs/planner/tsp/cost_matrix.h"

namespace gs::planner::test {

// Min-cost Hamiltonian path from `start` visiting every node; `closed` adds the arc back to
// start (the ATSP cycle). O(2^n n^2): n <= 14.
inline double heldKarp(const tsp::CostMatrix& c, int start, bool closed) {
  const int n = c.size();
  if (n <= 1) return 0.0;
  const double inf = std::numeric_limits<double>::infinity();
  const std::size_t full = std::size_t{1} << n;
  std::vector<double> dp(full * static_cast<std::size_t>(n), inf);
  auto at = [&](std::size_t mask, int j) -> double& {
    return dp[mask * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)];
  };
  at(std::size_t{1} << start, start) = 0.0;
  for (std::size_t mask = 1; mask < full; ++mask) {
    if (!(mask >> start & 1U)) continue;
    for (int j = 0; j < n; ++j) {
      const double base = at(mask, j);
      if (!(mask >> j & 1U) || base == inf) continue;
      for (int k = 0; k < n; ++k) {
        if (mask >> k & 1U) continue;
        const std::size_t next = mask | (std::size_t{1} << k);
        at(next, k) = std::min(at(next, k), base + c(j, k));
      }
    }
  }
  double best = inf;
  for (int j = 0; j < n; ++j) {
    if (j == start) continue;
    best = std::min(best, at(full - 1, j) + (closed ? c(j, start) : 0.0));
  }
  return best;
}

// Deterministic generator for test instances.
struct TestRng {
  std::uint64_t s;
  explicit TestRng(std::uint64_t seed) : s(seed * 2654435761ULL + 1) {}
  std::uint64_t next() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return s;
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  int below(int m) { return static_cast<int>(next() % static_cast<std::uint64_t>(m)); }
};

inline tsp::CostMatrix randomAsymmetric(int n, TestRng& rng, int max_cost = 100) {
  tsp::CostMatrix c(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) c(i, j) = i == j ? 0.0 : 1.0 + rng.below(max_cost);
  return c;
}

inline tsp::CostMatrix randomEuclidean(int n, TestRng& rng, double side = 1000.0) {
  std::vector<double> x(static_cast<std::size_t>(n)), y(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) x[i] = rng.uniform() * side, y[i] = rng.uniform() * side;
  tsp::CostMatrix c(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) c(i, j) = std::round(std::hypot(x[i] - x[j], y[i] - y[j]));
  return c;
}

}  // namespace gs::planner::test
