#pragma once
// `mission run` and `mission eval` around the processes: the drawn start set written for them,
// the evaluation of the outputs against the ground truth into metrics.json, the summary.

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gs/protocol/scenario.h"
#include "gs/sim/triangle_mesh.h"

namespace gs::experiments {

std::string fmt(double v, int prec = 1);  // fixed, `prec` decimals

// Start set K: the fleet's starts drawn from K on the ground truth, written into
// OUT/scenario.yaml (a copy of the scenario with those starts and an absolute mesh path) that
// gsd and every uav-sim then read. Returns that file, or "" after printing the error.
std::string writeStartSet(const protocol::Scenario& scenario, const std::string& file,
                          const sim::TriangleMesh& gt, const std::string& scene_dir,
                          std::uint64_t start_set, int uavs, const std::filesystem::path& out,
                          std::vector<protocol::UavStartSpec>& starts);

// The evaluation of a mission's outputs in `out` (mesh.ply, paths.csv) against the ground
// truth: coverage and error (also OUT/eval.json), and the flown paths' clearance, into metrics.
// `gt_mesh`: the ground truth if already loaded; with coverage_every > 0 also OUT/coverage.csv.
void evaluateOutputs(const protocol::Scenario& scenario, const std::string& scene_dir,
                     std::uint64_t seed, double coverage_every, const std::filesystem::path& out,
                     std::optional<sim::TriangleMesh> gt_mesh, nlohmann::json& metrics);

void printSummary(const nlohmann::json& metrics, const protocol::Scenario& scenario, int uavs,
                  const std::string& planner, const std::filesystem::path& out);

// `mission eval`: the evaluation `mission run` does after its processes end, on the outputs of
// a gsd started by other means (scripts/chaos.sh, the network-namespace test). gsd's
// metrics.json in OUT gets the evaluation's keys; the exit code is `mission run`'s.
int evalOutputs(const std::string& scenario_file, const std::filesystem::path& out,
                const std::string& scene_dir, std::uint64_t seed);

}  // namespace gs::experiments
