#pragma once
// `mission sweep`: the experiment grid of `mission run`s and its Table II / III aggregation.

#include <cstdint>
#include <filesystem>
#include <string>

namespace gs::experiments {

struct SweepOptions {
  std::string scenarios;  // comma list of scenario files
  std::string uavs = "1,3,5";
  std::string planners = "tsga,nnb";
  int trials = 1;
  // Randomized start sets per trial, each run besides the scenario's own starts: trial t
  // (seed 1000 + t) flies start sets seed * K + j, j = 0..K-1 (K = 1: the seed itself).
  int start_sets = 0;
  int jobs = 1;
  std::filesystem::path out;
  std::string scene_dir;
  int coverage_every = 60;     // sim seconds between coverage evaluations of each run
  bool oracle = true;          // run gs-oracle per scenario for the "÷ oracle" columns
  std::filesystem::path self;  // this executable, to start `mission run` children
};

// Runs the unfinished cells (a cell is finished when its metrics.json exists), then writes
// OUT/table2.md, OUT/table3.md and OUT/runs.csv. Returns 0 when no run failed and every run
// was safe, 1 when a run failed, else 5 (kExitUnsafe) when a UAV flew through the ground truth.
int runSweep(const SweepOptions& options);

}  // namespace gs::experiments
