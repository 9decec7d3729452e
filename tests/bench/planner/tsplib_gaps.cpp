#include "tsplib_gaps.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "gs/planner/tsp/local_search.h"
#include "gs/planner/tsp/tsplib.h"

namespace gs::planner::tsp::bench {
namespace {

struct Published {
  const char* name;
  double optimum;  // TSPLIB's optimal tour length, in its own rounding (nint EUC_2D, ATT)
};

// From the TSPLIB 95 list of optimal solutions (Reinelt); ordered by size.
constexpr Published kOptima[] = {
    {"att48", 10628},   {"eil51", 426},    {"berlin52", 7542}, {"st70", 675},
    {"kroA100", 21282}, {"ch150", 6528},   {"a280", 2579},     {"lin318", 42029},
    {"pcb442", 50778},  {"att532", 27686}, {"rat783", 8806},   {"pr1002", 259045},
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// The budget the benchmark uses everywhere: one kick per city (the planner's rounds use 200).
SolverConfig budget(int n, std::uint64_t seed) {
  SolverConfig c;
  c.max_kicks = n;
  c.seed = seed;
  return c;
}

}  // namespace

void runTsplib(const std::string& dir, int seeds) {
  std::printf(
      "TSPLIB instances in %s, %d seeds each, n double-bridge kicks; gap = cost / optimum - 1\n",
      dir.c_str(), seeds);
  std::printf("%-9s %5s %9s | %8s %8s %8s | %9s | %9s\n", "instance", "n", "optimum", "gap med",
              "gap best", "gap wrst", "ms median", "2-opt gap");
  int found = 0;
  for (const Published& p : kOptima) {
    const std::filesystem::path file = std::filesystem::path(dir) / (std::string(p.name) + ".tsp");
    std::ifstream in(file, std::ios::binary);
    if (!in) {
      std::printf("%-9s skipped: %s not found\n", p.name, file.c_str());
      continue;
    }
    std::ostringstream text;
    text << in.rdbuf();
    TsplibProblem problem;
    try {
      problem = parseTsplib(text.str());
    } catch (const TsplibError& e) {
      std::printf("%-9s skipped: %s: %s\n", p.name, file.c_str(), e.what());
      continue;
    }
    if (problem.type != TsplibType::kTsp) {
      std::printf("%-9s skipped: %s is not TYPE TSP\n", p.name, file.c_str());
      continue;
    }
    ++found;
    const int n = problem.dimension;
    const SymmetricInstance inst = SymmetricInstance::dense(problem.costMatrix());
    solveSymmetric(inst, budget(n, 1000));  // warm-up: neighbour lists' pages, caches
    std::vector<double> gaps, ms;
    for (int s = 1; s <= seeds; ++s) {
      const auto t0 = std::chrono::steady_clock::now();
      const Tour t = solveSymmetric(inst, budget(n, static_cast<std::uint64_t>(s)));
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      gaps.push_back(100.0 * (t.cost / p.optimum - 1.0));
    }
    const double two_opt_gap = 100.0 * (twoOptOnly(inst).cost / p.optimum - 1.0);
    const double gap_med = median(gaps), ms_med = median(ms);
    const double best = *std::min_element(gaps.begin(), gaps.end());
    const double worst = *std::max_element(gaps.begin(), gaps.end());
    std::printf("%-9s %5d %9.0f | %7.2f%% %7.2f%% %7.2f%% | %9.2f | %8.2f%%\n", p.name, n,
                p.optimum, gap_med, best, worst, ms_med, two_opt_gap);
    std::printf(
        "BENCH {\"bench\":\"tsp_tsplib\",\"instance\":\"%s\",\"n\":%d,\"optimum\":%.0f,"
        "\"seeds\":%d,\"gap_pct_median\":%.4f,\"gap_pct_best\":%.4f,\"gap_pct_worst\":%.4f,"
        "\"ms_median\":%.3f,\"two_opt_gap_pct\":%.4f}\n",
        p.name, n, p.optimum, seeds, gap_med, best, worst, ms_med, two_opt_gap);
    std::fflush(stdout);
  }
  if (found == 0) std::printf("bench_tsp: no TSPLIB instance found in %s\n", dir.c_str());
}

}  // namespace gs::planner::tsp::bench
