#include "gs/planner/tsp/atsp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>

#include "exact_solvers.h"

namespace gs::planner::tsp {
namespace {

using test::heldKarp;
using test::TestRng;

constexpr double kInf = std::numeric_limits<double>::infinity();

bool isPermutation(std::vector<int> order, int n) {
  std::sort(order.begin(), order.end());
  std::vector<int> ids(static_cast<std::size_t>(n));
  std::iota(ids.begin(), ids.end(), 0);
  return order == ids;
}

TEST(JonkerVolgenant, EncodeDecodeRoundTripBothDirections) {
  const std::vector<int> cycle{2, 0, 3, 1};
  const std::vector<int> tour = encodeJonkerVolgenant(cycle, 4);
  EXPECT_EQ(tour, (std::vector<int>{2, 6, 0, 4, 3, 7, 1, 5}));
  auto decoded = decodeJonkerVolgenant(tour, 4);
  ASSERT_TRUE(decoded.has_value());
  // Same cycle, rotated to start at city 0.
  EXPECT_EQ(*decoded, (std::vector<int>{0, 3, 1, 2}));
  std::vector<int> reversed(tour.rbegin(), tour.rend());
  decoded = decodeJonkerVolgenant(reversed, 4);
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(*decoded, (std::vector<int>{0, 3, 1, 2}));
}

TEST(JonkerVolgenant, DecodeRejectsToursThatSplitATwinPair) {
  EXPECT_FALSE(decodeJonkerVolgenant(std::vector<int>{0, 1, 2, 3}, 2).has_value());
  EXPECT_FALSE(decodeJonkerVolgenant(std::vector<int>{0, 3, 1, 2, 4, 5}, 3).has_value());
  EXPECT_FALSE(decodeJonkerVolgenant(std::vector<int>{0, 3, 1}, 2).has_value());
  EXPECT_FALSE(decodeJonkerVolgenant(std::vector<int>{0, 0, 1, 3}, 2).has_value());
}

TEST(JonkerVolgenant, TransformCostOfAnEncodedCycleIsTheAtspCostMinusPenalties) {
  TestRng rng(4);
  const CostMatrix c = test::randomAsymmetric(6, rng);
  const SymmetricInstance inst = SymmetricInstance::jonkerVolgenant(c);
  const std::vector<int> cycle{0, 4, 2, 5, 1, 3};
  const std::vector<int> tour = encodeJonkerVolgenant(cycle, 6);
  EXPECT_NEAR(tourCost(inst, tour) + 6 * inst.penalty(), cycleCost(c, cycle), 1e-9);
}

TEST(Atsp, MatchesHeldKarpOnRandomInstances) {
  int optimal = 0, total = 0;
  for (int seed = 0; seed < 100; ++seed) {
    TestRng rng(static_cast<std::uint64_t>(seed) + 101);
    const int n = 5 + seed % 8;
    const CostMatrix c = test::randomAsymmetric(n, rng);
    const double exact = heldKarp(c, 0, true);
    SolverConfig config;
    config.seed = static_cast<std::uint64_t>(seed);
    config.max_kicks = 100;
    const AtspResult r = solveAtsp(c, config);
    ASSERT_TRUE(isPermutation(r.order, n));
    EXPECT_TRUE(r.feasible);
    EXPECT_DOUBLE_EQ(r.cost, cycleCost(c, r.order));
    EXPECT_LE(r.cost, exact * 1.01 + 1e-9) << "seed " << seed;
    optimal += r.cost <= exact + 1e-9;
    ++total;
  }
  EXPECT_GE(optimal, total * 99 / 100);
}

TEST(Atsp, AvoidsForbiddenArcs) {
  // Only the cycle 0->1->2->3->4->0 avoids every forbidden arc.
  CostMatrix c(5, kInf);
  for (int i = 0; i < 5; ++i) c(i, i) = 0.0, c(i, (i + 1) % 5) = 10.0;
  c(0, 2) = c(2, 4) = 1.0;  // cheap arcs that lead nowhere feasible
  const AtspResult r = solveAtsp(c, SolverConfig{});
  EXPECT_TRUE(r.feasible);
  EXPECT_DOUBLE_EQ(r.cost, 50.0);
}

TEST(OpenPath, MatchesHeldKarpFromAFixedStart) {
  int optimal = 0, total = 0;
  for (int seed = 0; seed < 100; ++seed) {
    TestRng rng(static_cast<std::uint64_t>(seed) + 7001);
    const int n = 5 + seed % 8;
    const CostMatrix c = seed % 2 ? test::randomAsymmetric(n, rng) : test::randomEuclidean(n, rng);
    const int start = seed % n;
    const double exact = heldKarp(c, start, false);
    SolverConfig config;
    config.seed = static_cast<std::uint64_t>(seed);
    config.max_kicks = 100;
    const PathResult r = solveOpenPath(c, start, config);
    ASSERT_TRUE(isPermutation(r.order, n));
    EXPECT_EQ(r.order.front(), start);
    EXPECT_DOUBLE_EQ(r.cost, pathCost(c, r.order));
    EXPECT_LE(r.cost, exact * 1.01 + 1e-9) << "seed " << seed;
    optimal += r.cost <= exact + 1e-9;
    ++total;
  }
  EXPECT_GE(optimal, total * 99 / 100);
}

TEST(OpenPath, RejectsABadWarmStart) {
  const CostMatrix c(4, 1.0);
  EXPECT_THROW(solveOpenPath(c, 4, SolverConfig{}), std::invalid_argument);
  const std::vector<int> wrong_start{1, 0, 2, 3};
  EXPECT_THROW(solveOpenPath(c, 0, SolverConfig{}, wrong_start), std::invalid_argument);
  const std::vector<int> missing{0, 1, 2};
  EXPECT_THROW(solveOpenPath(c, 0, SolverConfig{}, missing), std::invalid_argument);
}

double bruteForceMaxUtility(const CostMatrix& f, int start) {
  std::vector<int> rest;
  for (int i = 0; i < f.size(); ++i)
    if (i != start) rest.push_back(i);
  double best = -kInf;
  do {
    std::vector<int> path{start};
    path.insert(path.end(), rest.begin(), rest.end());
    best = std::max(best, pathUtility(f, path));
  } while (std::next_permutation(rest.begin(), rest.end()));
  return best;
}

TEST(MaxUtilityPath, MatchesBruteForceOnSmallInstances) {
  for (int seed = 0; seed < 60; ++seed) {
    TestRng rng(static_cast<std::uint64_t>(seed) + 555);
    const int n = 3 + seed % 7;  // up to 9 nodes
    CostMatrix f(n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) f(i, j) = i == j ? 0.0 : rng.uniform();
    SolverConfig config;
    config.seed = static_cast<std::uint64_t>(seed);
    const UtilityPathResult r = solveMaxUtilityPath(f, 0, config);
    ASSERT_TRUE(isPermutation(r.order, n));
    EXPECT_EQ(r.order.front(), 0);
    EXPECT_NEAR(r.utility, bruteForceMaxUtility(f, 0), 1e-12) << "seed " << seed;
  }
}

TEST(MaxUtilityPath, PrefersTheHandComputedOrderOnFourClusters) {
  // Start s = 0 and clusters 1..4 along a line at x = 1, 2, 3, 10, s at x = 0; gains
  // g = {0.1, 0.2, 0.3, 0.4}; utility f(u, v) = g(v) * exp(-0.3 |x_u - x_v|).
  // Hand calculation: going out along the line, s-1-2-3-4, sums
  // 0.1 e^-0.3 + 0.2 e^-0.3 + 0.3 e^-0.3 + 0.4 e^-2.1 = 0.4445 + 0.0490 = 0.4935, while the
  // greedy start s-3 (0.3 e^-0.9 = 0.1220) cannot recover: s-3-2-1-4 gives 0.1220 + 0.1482 +
  // 0.0741 + 0.4 e^-2.7 (0.0269) = 0.3712. The line order is the best of all 24.
  const std::vector<double> x{0, 1, 2, 3, 10}, g{0, 0.1, 0.2, 0.3, 0.4};
  CostMatrix f(5);
  for (int u = 0; u < 5; ++u)
    for (int v = 0; v < 5; ++v)
      f(u, v) = u == v ? 0.0 : g[v] * std::exp(-0.3 * std::abs(x[u] - x[v]));
  const UtilityPathResult r = solveMaxUtilityPath(f, 0, SolverConfig{});
  EXPECT_EQ(r.order, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_NEAR(r.utility, 0.6 * std::exp(-0.3) + 0.4 * std::exp(-2.1), 1e-12);
  EXPECT_NEAR(r.utility, bruteForceMaxUtility(f, 0), 1e-12);
}

TEST(MaxUtilityPath, RejectsNonFiniteUtilities) {
  CostMatrix f(3, 0.5);
  f(1, 2) = kInf;
  EXPECT_THROW(solveMaxUtilityPath(f, 0, SolverConfig{}), std::invalid_argument);
}

TEST(Atsp, DeterministicPerSeed) {
  TestRng rng(77);
  const CostMatrix c = test::randomAsymmetric(80, rng);
  SolverConfig config;
  config.seed = 9;
  const AtspResult a = solveAtsp(c, config), b = solveAtsp(c, config);
  EXPECT_EQ(a.order, b.order);
}

}  // namespace
}  // namespace gs::planner::tsp
