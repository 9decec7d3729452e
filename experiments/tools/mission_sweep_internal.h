#pragma once
// What `mission sweep`'s grid runner (mission_sweep.cpp) and its aggregation into tables
// (mission_sweep_tables.cpp) share.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "mission_sweep.h"

namespace gs::experiments {

// One run of the grid.
struct SweepCell {
  std::string scenario;  // path as given
  std::string label;     // file stem
  int uavs = 1;
  std::string planner;
  int trial = 0;
  std::uint64_t start_set = 0;  // 0: the scenario's own starts
  std::filesystem::path dir;
  const char* starts() const { return start_set == 0 ? "own" : "random"; }
};

// A scenario's oracle, if its JSON is there: completion time and path length per fleet size,
// the share of the coverable surface its viewpoints cover by its own count (95 % without a
// JSON), and the coverage the mission evaluation gives its viewpoints flown (gs-oracle --fly;
// NaN if not flown).
struct SweepOracle {
  std::map<int, std::pair<double, double>> fleets;
  double coverage_pct = 95.0;
  double flown_coverage_pct = NAN;
  // The level a mission's coverage curve is compared at: the same evaluation when flown.
  double threshold_pct() const {
    return std::isfinite(flown_coverage_pct) ? flown_coverage_pct : coverage_pct;
  }
};

// Writes OUT/runs.csv, OUT/table2.md and OUT/table3.md from the runs' metrics.json; returns
// the runs in which a UAV flew through the ground truth ("dir (N crossings)").
std::vector<std::string> writeSweepTables(const SweepOptions& options,
                                          const std::vector<SweepCell>& cells,
                                          const std::map<std::string, SweepOracle>& oracles);

}  // namespace gs::experiments
