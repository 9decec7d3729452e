#pragma once
// bench_tsp part 1: the solver on TSPLIB instances whose optimal tour lengths are published, so
// that its quality is a gap to the optimum rather than a ratio to our own best run.

#include <string>

namespace gs::planner::tsp::bench {

// Solves every instance of the optima table found as DIR/<name>.tsp with `seeds` seeds (after
// one untimed warm-up solve) and prints a table and a `BENCH {json}` line per instance.
void runTsplib(const std::string& dir, int seeds);

}  // namespace gs::planner::tsp::bench
