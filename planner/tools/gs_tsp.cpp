// gs-tsp: solves a TSPLIB TSP or ATSP file with the planner's own iterated local search (2-opt,
// Or-opt and or-3opt moves, double-bridge kicks) so that it can be compared with LKH or
// Concorde on standard instances. Prints the tour in TSPLIB TOUR format (cost in the COMMENT
// line) on stdout and a one-line summary on stderr.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

#include "gs/planner/tsp/atsp.h"
#include "gs/planner/tsp/local_search.h"
#include "gs/planner/tsp/tsplib.h"

namespace tsp = gs::planner::tsp;

int main(int argc, char** argv) {
  CLI::App app{
      "Solve a TSPLIB TSP/ATSP instance with the planner's iterated local search (2-opt, "
      "Or-opt and or-3opt moves, double-bridge kicks); prints the tour in TSPLIB TOUR format"};
  std::string file;
  double time_limit_s = 0.0;
  std::uint64_t seed = 1;
  int iterations = 1000;
  int neighbours = 10;
  app.add_option("FILE", file, "TSPLIB file (TYPE TSP or ATSP)")->required();
  app.add_option("--time-limit", time_limit_s, "wall-clock limit in seconds (0: none)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--seed", seed, "random seed (same seed + iterations: same tour)");
  app.add_option("--iterations", iterations, "double-bridge kicks after the first local optimum")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--neighbours", neighbours, "candidate list length")->check(CLI::Range(1, 100));
  CLI11_PARSE(app, argc, argv);

  std::ifstream in(file, std::ios::binary);
  if (!in) {
    std::cerr << "gs-tsp: cannot open " << file << ": " << std::strerror(errno) << "\n";
    return 2;
  }
  std::ostringstream text;
  text << in.rdbuf();
  tsp::TsplibProblem problem;
  try {
    problem = tsp::parseTsplib(text.str());
  } catch (const tsp::TsplibError& e) {
    std::cerr << "gs-tsp: " << file << ": " << e.what() << "\n";
    return 2;
  }
  if (problem.type == tsp::TsplibType::kTour) {
    std::cerr << "gs-tsp: " << file << " is a TOUR file; expected TYPE TSP or ATSP\n";
    return 2;
  }

  tsp::SolverConfig config;
  config.seed = seed;
  config.max_kicks = iterations;
  config.time_limit_s = time_limit_s;
  config.neighbours = neighbours;
  const auto t0 = std::chrono::steady_clock::now();
  const tsp::CostMatrix costs = problem.costMatrix();
  std::vector<int> order;
  double cost = 0.0;
  if (problem.type == tsp::TsplibType::kTsp) {
    const tsp::Tour tour = tsp::solveSymmetric(tsp::SymmetricInstance::dense(costs), config);
    order = tour.order;
    cost = tour.cost;
  } else {
    const tsp::AtspResult r = tsp::solveAtsp(costs, config);
    order = r.order;
    cost = r.cost;
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const std::string name = (problem.name.empty() ? std::string("tour") : problem.name) + ".tour";
  std::cout << tsp::formatTour(name, order, cost);
  std::cerr << "gs-tsp: " << (problem.type == tsp::TsplibType::kTsp ? "TSP" : "ATSP") << " "
            << problem.dimension << " nodes, cost " << cost << ", " << ms << " ms\n";
  return 0;
}
