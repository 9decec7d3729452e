// Test helpers for `mission run` as a real process: one run of box_small with its metrics.json
// parsed, the real scenes' directory, a scenario copy with another time limit.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "process.h"

namespace gs::testing {

inline nlohmann::json runMission(const std::filesystem::path& out, uint64_t seed, int uavs = 2,
                                 std::vector<std::string> extra = {}) {
  Process mission;
  const auto scenario = sourceDir() / "sim_clients/scenarios/box_small.yaml";
  std::vector<std::string> args = {(binDir() / "mission").string(),
                                   "run",
                                   "--scenario",
                                   scenario.string(),
                                   "--uavs",
                                   std::to_string(uavs),
                                   "--seed",
                                   std::to_string(seed),
                                   "--out",
                                   out.string(),
                                   "--timeout",
                                   "240"};
  args.insert(args.end(), extra.begin(), extra.end());
  EXPECT_TRUE(mission.start(args, out.string() + ".log"));
  const int rc = mission.wait(std::chrono::seconds(300));
  EXPECT_EQ(rc, 0) << mission.log() << readFile(out / "logs" / "gsd.log");
  return nlohmann::json::parse(readFile(out / "metrics.json"), nullptr, false);
}

// GS_SCENE_DIR if it holds `mesh` (../shared/scenes), else empty: the caller skips then.
inline std::filesystem::path sceneDirWith(const std::string& mesh) {
  const char* env = std::getenv("GS_SCENE_DIR");
  const std::filesystem::path scenes = env != nullptr ? std::filesystem::path(env) : "";
  return !scenes.empty() && std::filesystem::exists(scenes / mesh) ? scenes : "";
}

// sim_clients/scenarios/`name` with its sim-time limit set to `timeout_s`, written to `to`.
// false if the scenario has no limit to replace.
inline bool writeScenarioWithTimeout(const std::string& name, int timeout_s,
                                     const std::filesystem::path& to) {
  const std::string limit = "timeout: " + std::to_string(timeout_s);
  const std::string yaml = std::regex_replace(
      readFile(sourceDir() / "sim_clients/scenarios" / name), std::regex("timeout: [0-9]+"), limit);
  std::ofstream(to) << yaml;
  return yaml.find(limit) != std::string::npos;
}

}  // namespace gs::testing
