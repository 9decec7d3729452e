// `mission run`'s safety outputs from a hand-made paths.csv: the clearance and crossings of
// the ground truth, the UAV-UAV separation, the verdict, its summary lines and exit code.
#include "gs/experiments/mission_safety.h"

#include <gtest/gtest.h>

#include <fstream>

#include "gs/sim/mesh_primitives.h"

namespace gs::experiments {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sim::makeBox;
using sim::RaycastScene;

fs::path writePaths(const std::string& name, const std::string& rows) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::create_directories(dir);
  std::ofstream(dir / "paths.csv") << "uav,t,x,y,z,yaw\n" << rows;
  return dir;
}

TEST(MissionSafety, ACrossingMakesTheMissionUnsafe) {
  auto box = RaycastScene::build(makeBox({0, 0, 0}, {2, 2, 2}));
  ASSERT_TRUE(box);
  // UAV 1 flies through the box from x = -1 to x = 3 between t = 10 and 14 s; UAV 0 hovers
  // 1.5 m west of it, at 3 m from UAV 1's start.
  const fs::path dir = writePaths("gs_safety_unsafe",
                                  "0,0,-2.5,1,1,0\n1,0,-1,4,1,0\n0,20,-2.5,1,1,0\n"
                                  "1,10,-1,1,1,0\n1,14,3,1,1,0\n");
  json m = {{"state", "complete"}};
  writeClearance(*box, dir, 0.5, m);
  writeSeparation(dir, m);
  EXPECT_EQ(m["surface_crossings"], 1);
  EXPECT_EQ(m["safe"], false);
  EXPECT_NEAR(m["first_crossing_at"]["t_s"].get<double>(), 11.0, 1e-5);  // meets x = 0
  EXPECT_EQ(m["first_crossing_at"]["uav"], 1);
  EXPECT_NEAR(m["first_crossing_at"]["position"][0].get<double>(), 0.0, 1e-5);
  // UAV 1's samples at 10 s and 14 s, (-1, 1, 1) and (3, 1, 1), are 1 m off the faces x = 0
  // and x = 2 (the first is reported); UAV 0 is 2.5 m away.
  EXPECT_NEAR(m["min_clearance_m"].get<double>(), 1.0, 1e-5);
  EXPECT_EQ(m["min_clearance_at"]["uav"], 1);
  EXPECT_DOUBLE_EQ(m["min_clearance_at"]["t_s"].get<double>(), 10.0);
  // UAV 1 comes within 1.5 m of UAV 0 at t = 10 s ((-1, 1, 1) against (-2.5, 1, 1)).
  EXPECT_DOUBLE_EQ(m["min_separation_m"].get<double>(), 1.5);
  EXPECT_EQ(m["min_separation_at"]["uavs"], json::array({0, 1}));
  EXPECT_DOUBLE_EQ(m["min_separation_at"]["t_s"].get<double>(), 10.0);
  EXPECT_EQ(m["min_separation_at"]["positions"][1], json::array({-1.0, 1.0, 1.0}));

  const std::string line = unsafeLine(m);
  EXPECT_EQ(line.rfind("UNSAFE: 1 surface crossing, closest approach 1.000 m (UAV 1 at", 0), 0u)
      << line;
  EXPECT_NE(line.find("first crossing (UAV 1 at t=11.0 s, (0.00, 1.00, 1.00))"), std::string::npos)
      << line;
  EXPECT_NE(separationLine(m, 1.0).find("1.50 m (UAVs 0 and 1 at t=10.0 s), closer than 2"),
            std::string::npos)
      << separationLine(m, 1.0);
  EXPECT_EQ(separationLine(m, 0.5).find("closer"), std::string::npos);
  // Unsafe wins over success and over "did not complete", not over a failed run.
  EXPECT_EQ(missionExitCode(0, m), kExitUnsafe);
  EXPECT_EQ(missionExitCode(3, m), kExitUnsafe);
  EXPECT_EQ(missionExitCode(1, m), 1);
  fs::remove_all(dir);
}

TEST(MissionSafety, ASafeMissionAndAnUncheckedOne) {
  auto box = RaycastScene::build(makeBox({0, 0, 0}, {2, 2, 2}));
  ASSERT_TRUE(box);
  const fs::path dir = writePaths("gs_safety_safe", "0,0,-2,1,1,0\n0,5,-2,5,1,0\n");
  json m = {{"state", "complete"}};
  writeClearance(*box, dir, 0.5, m);
  writeSeparation(dir, m);
  EXPECT_EQ(m["surface_crossings"], 0);
  EXPECT_EQ(m["safe"], true);
  EXPECT_FALSE(m.contains("first_crossing_at"));
  EXPECT_TRUE(m["min_separation_m"].is_null());  // one UAV
  EXPECT_FALSE(m.contains("min_separation_at"));
  EXPECT_EQ(unsafeLine(m), "");
  EXPECT_EQ(separationLine(m, 0.5), "  UAV separation       - (one UAV)\n");
  EXPECT_EQ(missionExitCode(0, m), 0);
  m["state"] = "aborted";
  EXPECT_EQ(missionExitCode(0, m), 3);
  // Not evaluated (--no-eval): no verdict, no unsafe exit.
  json unchecked = {{"state", "complete"}};
  EXPECT_EQ(unsafeLine(unchecked), "");
  EXPECT_EQ(missionExitCode(0, unchecked), 0);

  json starts;
  recordStarts(starts, 7, {{{1, 2, 3}, 45.5}});
  EXPECT_EQ(starts["start_set"], 7);
  EXPECT_EQ(starts["starts"], json::parse("[[1.0, 2.0, 3.0, 45.5]]"));
  EXPECT_EQ(startLine(starts), "  starts               start set 7\n");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gs::experiments
