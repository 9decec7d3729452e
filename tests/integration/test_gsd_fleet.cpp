// gsd with real uav-sim processes: a UAV killed mid-mission, and a UAV speaking another
// protocol version.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include "gs/protocol/dds.h"
#include "gs_messages.h"
#include "gsd_fixture.h"

namespace gs::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

TEST(GsdFleet, KilledUavIsLostItsClustersReallocatedAndTheMissionCompletes) {
  const auto dir = tempDir("fleet_kill");
  const auto scenario = (sourceDir() / "sim_clients/scenarios/box_small.yaml").string();
  Gsd gsd(dir, scenario, 2, {"--lost-timeout", "4"});
  ASSERT_TRUE(gsd.ok()) << gsd.process.log();
  gsd.collectEvents();
  Process uav0, uav1;
  for (auto [p, id] : {std::pair{&uav0, 0}, std::pair{&uav1, 1}}) {
    ASSERT_TRUE(p->start(
        {(binDir() / "uav-sim").string(), "--id", std::to_string(id), "--scenario", scenario,
         "--domain", std::to_string(gsd.domain()), "--partition", gsd.partition()},
        dir / ("uav" + std::to_string(id) + ".log")));
  }
  // Wait until both fly planned paths, then kill UAV 1 without warning.
  ASSERT_TRUE(gsd.waitForEvent(
      [](const std::string& t, const json& d) {
        if (t != "plan") return false;
        for (const auto& u : d["uavs"]) {
          if (u["uav"] == 1 && u["waypoints"].get<int>() > 0) return true;
        }
        return false;
      },
      std::chrono::seconds(60)))
      << gsd.process.log();
  uav1.kill(SIGKILL);
  EXPECT_EQ(gsd.process.wait(std::chrono::seconds(240)), 0) << gsd.process.log();
  EXPECT_EQ(uav0.wait(std::chrono::seconds(30)), 0) << uav0.log();

  // The event stream shows UAV 1 lost with the clusters it held, then a plan for UAV 0.
  const auto events = gsd.events();
  size_t lost_at = events.size();
  for (size_t i = 0; i < events.size(); ++i) {
    const auto& [t, d] = events[i];
    if (t == "uav" && d["uav"] == 1 && d["event"] == "lost") {
      lost_at = i;
      EXPECT_TRUE(d.contains("clusters"));
      break;
    }
  }
  ASSERT_LT(lost_at, events.size()) << "no lost event for UAV 1";
  bool replanned = false;
  for (size_t i = lost_at + 1; i < events.size(); ++i) {
    const auto& [t, d] = events[i];
    if (t != "plan") continue;
    for (const auto& u : d["uavs"]) replanned = replanned || u["uav"] == 0;
  }
  EXPECT_TRUE(replanned) << "UAV 0 got no plan after UAV 1 was lost";
  const json m = json::parse(readFile(dir / "out" / "metrics.json"), nullptr, false);
  ASSERT_FALSE(m.is_discarded());
  EXPECT_EQ(m["state"], "complete");
  fs::remove_all(dir);
}

TEST(GsdFleet, RestartedUavComesBackAndGetsNewWork) {
  const auto dir = tempDir("fleet_back");
  const auto scenario = (sourceDir() / "sim_clients/scenarios/box_small.yaml").string();
  Gsd gsd(dir, scenario, 2, {"--lost-timeout", "4"});
  ASSERT_TRUE(gsd.ok()) << gsd.process.log();
  gsd.collectEvents();
  auto startUav = [&](Process& p, int id, const std::string& tag) {
    return p.start(
        {(binDir() / "uav-sim").string(), "--id", std::to_string(id), "--scenario", scenario,
         "--domain", std::to_string(gsd.domain()), "--partition", gsd.partition()},
        dir / ("uav" + tag + ".log"));
  };
  Process uav0, uav1, uav1_again;
  ASSERT_TRUE(startUav(uav0, 0, "0"));
  ASSERT_TRUE(startUav(uav1, 1, "1"));
  auto planFor = [](int id) {
    return [id](const std::string& t, const json& d) {
      if (t != "plan") return false;
      for (const auto& u : d["uavs"]) {
        if (u["uav"] == id && u["waypoints"].get<int>() > 0) return true;
      }
      return false;
    };
  };
  ASSERT_TRUE(gsd.waitForEvent(planFor(1), std::chrono::seconds(60))) << gsd.process.log();
  uav1.kill(SIGKILL);
  ASSERT_TRUE(startUav(uav1_again, 1, "1b"));
  EXPECT_TRUE(gsd.waitForEvent(
      [](const std::string& t, const json& d) {
        return t == "uav" && d["uav"] == 1 && d["event"] == "back";
      },
      std::chrono::seconds(30)))
      << gsd.process.log();
  EXPECT_EQ(gsd.process.wait(std::chrono::seconds(240)), 0) << gsd.process.log();
  // After coming back, UAV 1 was planned again.
  const auto events = gsd.events();
  size_t back = events.size();
  for (size_t i = 0; i < events.size(); ++i) {
    if (events[i].first == "uav" && events[i].second["uav"] == 1 &&
        events[i].second["event"] == "back") {
      back = i;
    }
  }
  ASSERT_LT(back, events.size());
  bool planned = false;
  for (size_t i = back + 1; i < events.size(); ++i)
    planned = planned || planFor(1)(events[i].first, events[i].second);
  EXPECT_TRUE(planned) << "UAV 1 got no plan after coming back";
  fs::remove_all(dir);
}

TEST(GsdFleet, UavSpeakingAnotherProtocolVersionIsRefusedNamingBothVersions) {
  const auto dir = tempDir("fleet_version");
  const auto scenario = (sourceDir() / "sim_clients/scenarios/box_small.yaml").string();
  Gsd gsd(dir, scenario, 1, {"--start-timeout", "30"});
  ASSERT_TRUE(gsd.ok()) << gsd.process.log();
  gsd.collectEvents();

  protocol::DdsConfig cfg;
  cfg.domain_id = gsd.domain();
  cfg.partition = gsd.partition();
  auto participant = protocol::Participant::create(cfg);
  ASSERT_TRUE(participant.ok()) << participant.error().message();
  // Written through the raw C API: our own Writer refuses to send a foreign version.
  const dds_entity_t topic =
      dds_create_topic((*participant)->handle(), &gs_idl_UavHello_desc,
                       protocol::topicName<protocol::UavHello>(), nullptr, nullptr);
  ASSERT_GT(topic, 0);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t writer = dds_create_writer((*participant)->publisher(), topic, qos, nullptr);
  dds_delete_qos(qos);
  ASSERT_GT(writer, 0);
  gs_idl_UavHello hello{};
  hello.uav_id = 3;
  hello.protocol_version = protocol::kProtocolVersion + 97;
  hello.camera.width = 64;
  hello.camera.height = 48;
  hello.camera.fx = hello.camera.fy = 32;
  hello.camera.cx = 31.5;
  hello.camera.cy = 23.5;
  hello.camera.min_range = 0.5;
  hello.camera.max_range = 8;
  hello.camera.T_B_C.orientation.w = 1;
  ASSERT_EQ(dds_write(writer, &hello), DDS_RETCODE_OK);

  const std::string theirs = std::to_string(protocol::kProtocolVersion + 97);
  const std::string ours = std::to_string(protocol::kProtocolVersion);
  EXPECT_TRUE(gsd.waitForEvent(
      [&](const std::string& t, const json& d) {
        if (t != "rejected" || d["field"] != "protocol_version") return false;
        const std::string r = d["reason"];
        return r.find(theirs) != std::string::npos && r.find(ours) != std::string::npos &&
               r.find("UAV 3") != std::string::npos;
      },
      std::chrono::seconds(20)))
      << gsd.process.log();
  const json uavs = gsd.get("/api/v1/uavs");
  EXPECT_TRUE(uavs.is_array() && uavs.empty()) << uavs.dump();
  const std::string log = gsd.process.log();
  EXPECT_NE(log.find("protocol_version"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gs::testing
