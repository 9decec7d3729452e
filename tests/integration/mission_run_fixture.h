// Test helper: one `mission run` of box_small as a real process, its metrics.json parsed.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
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

}  // namespace gs::testing
