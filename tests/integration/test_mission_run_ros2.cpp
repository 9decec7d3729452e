// `mission run` over ROS 2 (issue 24): the same missions as the native wire, plans seen by a
// plain DDS reader of the ROS 2 types, the power plant on both wires.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gs/protocol/ros2/dds.h"
#include "mission_run_fixture.h"
#include "process.h"

namespace gs::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

TEST(MissionRun, Ros2WireUnderSecurityCompletesLikeTheNativeFreeRunningRun) {
  // The same seed flown natively and over the ROS 2 wire (free-running both: ROS 2 UAVs fly in
  // real time), each under DDS Security (mission run's default). Free-running runs differ in
  // timing, so the comparison is a tolerance, not equality.
  const auto dir = tempDir("mission_ros2");
  const json native = runMission(dir / "native", 5, 2, {"--free-running"});
  const json ros2 = runMission(dir / "ros2", 5, 2, {"--ros2"});
  ASSERT_FALSE(native.is_discarded() || ros2.is_discarded());
  EXPECT_EQ(ros2["state"], "complete");
  EXPECT_EQ(ros2["fleet_authenticated"], true);
  EXPECT_EQ(ros2["frames_rejected"], 0);
  EXPECT_EQ(ros2["surface_crossings"], 0);
  EXPECT_EQ(ros2["safe"], true);
  EXPECT_GE(ros2["min_separation_m"].get<double>(), 1.0 - 1e-6);
  EXPECT_GE(ros2["coverage_pct"].get<double>(), 90.0);
  EXPECT_NEAR(ros2["coverage_pct"].get<double>(), native["coverage_pct"].get<double>(), 3.0);
  EXPECT_GT(ros2["frames"].get<int>(), native["frames"].get<int>() / 2);
  fs::remove_all(dir);
}

// The real power plant over the ROS 2 wire, 3 UAVs, against the native run of the same seed,
// both free-running and cut at 600 s of sim time (a minute each here): the same coverage
// within a few points (timing differs run to run), and both safe. The whole missions are in
// docs/EXPERIMENTS.md (scripts/ros2_compare.sh).
// The acceptance, literally: a plain DDS reader using the ROS 2 types receives
// nav_msgs/Path plans on rt/uav0/plan while `mission run --ros2` flies (without DDS Security,
// which would keep this reader out).
TEST(MissionRun, Ros2PlansReachAPlainDdsReaderDuringTheRun) {
  const auto dir = tempDir("mission_ros2_reader");
  const uint32_t domain = testDomain(77);
  protocol::DdsConfig c;
  c.domain_id = domain;
  auto participant = protocol::Participant::create(c);
  ASSERT_TRUE(participant.ok()) << participant.error().message();
  auto plans = protocol::ros2::Ros2Reader<protocol::ros2::Path>::create(
      *participant, "uav0/plan", protocol::ros2::Ros2Qos::latched());
  ASSERT_TRUE(plans.ok());
  Process mission;
  ASSERT_TRUE(
      mission.start({(binDir() / "mission").string(), "run", "--scenario",
                     (sourceDir() / "sim_clients/scenarios/box_small.yaml").string(), "--uavs", "2",
                     "--seed", "5", "--ros2", "--no-security", "--domain", std::to_string(domain),
                     "--out", (dir / "o").string(), "--timeout", "240"},
                    dir / "log"));
  size_t received = 0, poses = 0;
  while (mission.running()) {
    for (const auto& p : plans->take().messages) {
      ++received;
      poses += p.poses.size();
      EXPECT_EQ(p.header.frame_id, "map");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(mission.wait(std::chrono::seconds(10)), 0) << mission.log();
  EXPECT_GT(received, 1u) << mission.log();
  EXPECT_GT(poses, 0u);
  EXPECT_NE(mission.log().find("ROS 2 topics on DDS domain " + std::to_string(domain)),
            std::string::npos)
      << mission.log();
  fs::remove_all(dir);
}

TEST(MissionRun, Ros2WireOnThePowerPlantMapsLikeTheNativeWire) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "two free-running missions compared by what they map in 60 s of wall time: "
                  "not meaningful with processes several times slower (sanitizer build)";
#endif
  const fs::path scenes = sceneDirWith("powerplant_65m.ply");
  if (scenes.empty()) {
    GTEST_SKIP() << "GS_SCENE_DIR lacks powerplant_65m.ply (../shared/scenes); skipping";
  }
  const auto dir = tempDir("mission_ros2_plant");
  ASSERT_TRUE(writeScenarioWithTimeout("S1_powerplant.yaml", 600, dir / "plant.yaml"));
  std::map<std::string, json> runs;
  for (const std::string wire : {"native", "ros2"}) {
    Process p;
    ASSERT_TRUE(p.start(
        {(binDir() / "mission").string(), "run", "--scenario", (dir / "plant.yaml").string(),
         "--scene-dir", scenes.string(), "--uavs", "3", "--seed", "1000", "--out",
         (dir / wire).string(), "--timeout", "400", wire == "ros2" ? "--ros2" : "--free-running"},
        dir / (wire + ".log")));
    const int rc = p.wait(std::chrono::seconds(480));
    EXPECT_EQ(rc, 3) << p.log();  // aborted at the sim-time limit, as asked
    runs[wire] = json::parse(readFile(dir / wire / "metrics.json"), nullptr, false);
    ASSERT_FALSE(runs[wire].is_discarded()) << p.log();
  }
  const json& n = runs["native"];
  const json& r = runs["ros2"];
  EXPECT_EQ(n["end_reason"], "sim-time limit reached");
  EXPECT_EQ(r["end_reason"], "sim-time limit reached");
  EXPECT_EQ(r["fleet_authenticated"], true);
  EXPECT_EQ(r["surface_crossings"], 0);
  EXPECT_EQ(n["surface_crossings"], 0);
  EXPECT_GE(r["min_separation_m"].get<double>(), 2.0);
  EXPECT_GT(r["coverage_pct"].get<double>(), 30.0);
  EXPECT_NEAR(r["coverage_pct"].get<double>(), n["coverage_pct"].get<double>(), 6.0);
  EXPECT_GT(r["frames"].get<int>(), n["frames"].get<int>() * 8 / 10);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gs::testing
