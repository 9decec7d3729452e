#include "gs/planner/tsp/local_search.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "exact_solvers.h"

namespace gs::planner::tsp {
namespace {

using test::heldKarp;
using test::TestRng;

bool isPermutation(std::vector<int> order, int n) {
  std::sort(order.begin(), order.end());
  std::vector<int> ids(static_cast<std::size_t>(n));
  std::iota(ids.begin(), ids.end(), 0);
  return order == ids;
}

TEST(LocalSearch, MatchesHeldKarpOnSmallEuclideanInstances) {
  int optimal = 0, total = 0;
  for (int seed = 0; seed < 100; ++seed) {
    TestRng rng(static_cast<std::uint64_t>(seed) + 11);
    const int n = 5 + seed % 8;
    CostMatrix c = test::randomEuclidean(n, rng);
    const double exact = heldKarp(c, 0, true);
    SolverConfig config;
    config.seed = static_cast<std::uint64_t>(seed);
    config.max_kicks = 50;
    const Tour tour = solveSymmetric(SymmetricInstance::dense(c), config);
    ASSERT_TRUE(isPermutation(tour.order, n));
    EXPECT_LE(tour.cost, exact * 1.01 + 1e-9) << "seed " << seed;
    EXPECT_GE(tour.cost, exact - 1e-9);
    optimal += tour.cost <= exact + 1e-9;
    ++total;
  }
  EXPECT_GE(optimal, total * 99 / 100);
}

TEST(LocalSearch, ReportedCostIsTheTourCost) {
  TestRng rng(5);
  const SymmetricInstance inst = SymmetricInstance::dense(test::randomEuclidean(60, rng));
  const Tour tour = solveSymmetric(inst, SolverConfig{});
  EXPECT_DOUBLE_EQ(tour.cost, tourCost(inst, tour.order));
}

TEST(LocalSearch, DeterministicForASeedAndKickBudget) {
  TestRng rng(7);
  const SymmetricInstance inst = SymmetricInstance::dense(test::randomEuclidean(150, rng));
  SolverConfig config;
  config.seed = 42;
  config.max_kicks = 100;
  const Tour a = solveSymmetric(inst, config);
  const Tour b = solveSymmetric(inst, config);
  EXPECT_EQ(a.order, b.order);
  EXPECT_EQ(a.cost, b.cost);
}

TEST(LocalSearch, FindsTheKnownOptimumOfPointsOnACircle) {
  const int n = 150;
  TestRng rng(3);
  std::vector<int> perm(static_cast<std::size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  for (int i = n - 1; i > 0; --i) std::swap(perm[i], perm[rng.below(i + 1)]);
  CostMatrix c(n);
  auto point = [&](int i) {
    const double a = 2.0 * std::numbers::pi * perm[i] / n;
    return std::pair{100.0 * std::cos(a), 100.0 * std::sin(a)};
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      auto [xi, yi] = point(i);
      auto [xj, yj] = point(j);
      c(i, j) = std::hypot(xi - xj, yi - yj);
    }
  const double optimum = n * 2.0 * 100.0 * std::sin(std::numbers::pi / n);
  const Tour tour = solveSymmetric(SymmetricInstance::dense(c), SolverConfig{});
  EXPECT_NEAR(tour.cost, optimum, 1e-6 * optimum);
}

TEST(LocalSearch, GridTourWithinAFewPercentOfOptimumAndNeverWorseThanTwoOpt) {
  // A 12 x 14 grid of unit spacing: the optimal tour has length 168 (an even grid).
  const int w = 12, h = 14, n = w * h;
  CostMatrix c(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) c(i, j) = std::hypot(double(i % w - j % w), double(i / w - j / w));
  const SymmetricInstance inst = SymmetricInstance::dense(c);
  SolverConfig config;
  config.max_kicks = 2000;
  const Tour ils = solveSymmetric(inst, config);
  const Tour two_opt = twoOptOnly(inst);
  EXPECT_LE(ils.cost, 168.0 * 1.03);
  EXPECT_LE(ils.cost, two_opt.cost + 1e-9);
}

TEST(LocalSearch, RandomEuclideanNeverWorseThanTwoOptBaseline) {
  for (int n : {100, 200}) {
    TestRng rng(static_cast<std::uint64_t>(n));
    const SymmetricInstance inst = SymmetricInstance::dense(test::randomEuclidean(n, rng));
    const Tour ils = solveSymmetric(inst, SolverConfig{});
    const Tour two_opt = twoOptOnly(inst);
    EXPECT_LE(ils.cost, two_opt.cost) << n;
    // The iterated search (kicks, Or-opt, or-3opt) is markedly better than 2-opt on random
    // instances.
    EXPECT_LT(ils.cost, 0.98 * two_opt.cost) << n;
  }
}

TEST(LocalSearch, WarmStartFromATourOnlyImprovesIt) {
  TestRng rng(21);
  const SymmetricInstance inst = SymmetricInstance::dense(test::randomEuclidean(80, rng));
  std::vector<int> initial(80);
  std::iota(initial.begin(), initial.end(), 0);
  const double before = tourCost(inst, initial);
  SolverConfig config;
  config.max_kicks = 0;
  const std::vector<int> active{3, 4, 5};
  const Tour tour = solveSymmetric(inst, config, initial, active);
  EXPECT_TRUE(isPermutation(tour.order, 80));
  EXPECT_LE(tour.cost, before);
}

TEST(LocalSearch, RejectsBadInput) {
  CostMatrix asym(4, 1.0);
  asym(0, 1) = 5.0;
  EXPECT_THROW(SymmetricInstance::dense(asym), std::invalid_argument);
  CostMatrix with_nan(3, 1.0);
  with_nan(1, 2) = with_nan(2, 1) = std::nan("");
  EXPECT_THROW(SymmetricInstance::dense(with_nan), std::invalid_argument);
  const SymmetricInstance inst = SymmetricInstance::dense(CostMatrix(5, 1.0));
  const std::vector<int> duplicate{0, 1, 1, 3, 4};
  EXPECT_THROW(solveSymmetric(inst, SolverConfig{}, duplicate), std::invalid_argument);
  const std::vector<int> short_tour{0, 1, 2};
  EXPECT_THROW(solveSymmetric(inst, SolverConfig{}, short_tour), std::invalid_argument);
  const std::vector<int> ok{0, 1, 2, 3, 4}, bad_active{7};
  EXPECT_THROW(solveSymmetric(inst, SolverConfig{}, ok, bad_active), std::invalid_argument);
}

TEST(LocalSearch, TinyInstances) {
  for (int n = 0; n <= 4; ++n) {
    TestRng rng(static_cast<std::uint64_t>(n) + 1);
    const SymmetricInstance inst = SymmetricInstance::dense(test::randomEuclidean(n, rng));
    const Tour tour = solveSymmetric(inst, SolverConfig{});
    EXPECT_TRUE(isPermutation(tour.order, n));
  }
}

}  // namespace
}  // namespace gs::planner::tsp
