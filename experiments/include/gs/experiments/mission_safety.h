#pragma once
// `mission run`'s flight-safety outputs: the flown paths (OUT/paths.csv) against the ground
// truth and against each other, the start poses, and the verdict in metrics.json and the
// summary.

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gs/protocol/scenario.h"
#include "gs/sim/raycast_scene.h"

namespace gs::experiments {

// `mission run` exit code of a mission in which a UAV flew through the ground truth
// (surface_crossings > 0); it takes precedence over 3 (the mission did not complete).
constexpr int kExitUnsafe = 5;

// metrics["start_set"] (0: the scenario's own starts) and metrics["starts"], one
// [x, y, z, yaw_deg] per UAV.
void recordStarts(nlohmann::json& metrics, std::uint64_t start_set,
                  const std::vector<protocol::UavStartSpec>& starts);

// Clearance to the ground truth (min_clearance_m, min_clearance_at,
// time_within_collision_radius_s, surface_crossings) and the verdict `safe` (no crossing).
// Nothing is written when paths.csv is missing or unreadable.
void writeClearance(const sim::RaycastScene& gt, const std::filesystem::path& out, double radius,
                    nlohmann::json& metrics);

// UAV-UAV separation at equal sim time (min_separation_m, min_separation_at {uavs, t_s,
// positions}); min_separation_m is null when fewer than two UAVs flew.
void writeSeparation(const std::filesystem::path& out, nlohmann::json& metrics);

// Summary lines for the start set, the separation and, for an unsafe mission, the
// "UNSAFE: ..." headline; empty parts are left out.
std::string startLine(const nlohmann::json& metrics);
std::string separationLine(const nlohmann::json& metrics, double radius);
std::string unsafeLine(const nlohmann::json& metrics);  // "" when safe or unchecked

// The exit code of `mission run` from the processes' outcome `rc` (0 fine, 1 a start failure,
// 3 gsd failed or the mission did not complete) and the metrics: kExitUnsafe when a UAV flew
// through the ground truth, unless the run failed outright (1).
int missionExitCode(int rc, const nlohmann::json& metrics);

}  // namespace gs::experiments
