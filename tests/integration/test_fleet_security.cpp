// A secure fleet end to end (issue 23 item 1), real processes: gsd --security and uav-sim
// --security with the keys `gsd keys init` makes. Outsiders — no certificate, a certificate of
// another fleet's CA, or a fleet certificate used for another UAV's id — cannot register,
// inject a frame or change any state, while the real fleet completes its mission.

#include <gtest/gtest.h>

#include <filesystem>

#include "gs/protocol/fleet_keys.h"
#include "gsd_fixture.h"

namespace gs::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kBox = (sourceDir() / "sim_clients/scenarios/box_small.yaml").string();

// A key directory whose uav<as_id>/ holds the files of `real` UAV `real_id`: a UAV's
// certificate presented for another id.
void borrowIdentity(const fs::path& fleet, uint32_t real_id, const fs::path& out, uint32_t as_id) {
  fs::create_directories(out / protocol::uavIdentity(as_id));
  for (const char* f : {"identity_ca.pem", "permissions_ca.pem", "governance.p7s"}) {
    fs::copy_file(fleet / f, out / f);
  }
  for (const char* f : {"cert.pem", "key.pem", "permissions.p7s"}) {
    fs::copy_file(fleet / protocol::uavIdentity(real_id) / f,
                  out / protocol::uavIdentity(as_id) / f);
  }
}

struct SecureFleet {
  explicit SecureFleet(const fs::path& dir)
      : dir(dir), keys(makeKeys(dir / "keys")), gsd(dir, kBox, 2, {"--security", keys.string()}) {}
  static fs::path makeKeys(const fs::path& keys) {
    protocol::FleetKeysOptions o;
    o.uavs = 2;
    EXPECT_FALSE(protocol::makeFleetKeys(keys, o));
    return keys;
  }
  bool startUav(Process& p, int id, const std::string& tag, const fs::path& security) {
    std::vector<std::string> args = {(binDir() / "uav-sim").string(),
                                     "--id",
                                     std::to_string(id),
                                     "--scenario",
                                     kBox,
                                     "--domain",
                                     std::to_string(gsd.domain()),
                                     "--partition",
                                     gsd.partition()};
    if (!security.empty()) args.insert(args.end(), {"--security", security.string()});
    return p.start(args, dir / ("uav" + tag + ".log"));
  }
  fs::path dir, keys;
  Gsd gsd;
};

TEST(FleetSecurity, OutsidersCannotJoinInjectOrDisturbAndTheFleetCompletes) {
  const auto dir = tempDir("fleet_security");
  SecureFleet f(dir);
  ASSERT_TRUE(f.gsd.ok()) << f.gsd.process.log();
  // The outsiders, started first and left running for the whole mission.
  fs::path foreign = dir / "foreign";
  ASSERT_FALSE(protocol::makeFleetKeys(foreign, protocol::FleetKeysOptions{}));
  fs::path borrowed = dir / "borrowed";
  borrowIdentity(f.keys, 1, borrowed, 0);
  Process plain, other_ca, impostor;
  ASSERT_TRUE(f.startUav(plain, 0, "plain", ""));
  ASSERT_TRUE(f.startUav(other_ca, 0, "foreign", foreign));
  ASSERT_TRUE(f.startUav(impostor, 0, "impostor", borrowed));

  // The impostor authenticates (its certificate is the fleet's) and says hello for id 0: the
  // station refuses it by certificate. The other two are never heard at all.
  json status;
  for (int i = 0; i < 200; ++i) {
    status = f.gsd.get("/api/v1/status");
    if (!status.is_null() && status.value("hellos_refused", 0) > 0) break;
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_FALSE(status.is_null());
  EXPECT_GT(status.value("hellos_refused", 0), 0) << status.dump();
  std::this_thread::sleep_for(3s);  // time for any outsider that could get in to do so
  status = f.gsd.get("/api/v1/status");
  EXPECT_EQ(status["uavs_registered"], 0) << status.dump();
  EXPECT_EQ(status["frames_received"], 0);
  EXPECT_EQ(status["state"], "waiting");
  EXPECT_EQ(status["fleet_authenticated"], true);
  EXPECT_NE(f.gsd.process.log().find("not the one authenticated as uav0"), std::string::npos)
      << f.gsd.process.log();

  Process u0, u1;
  ASSERT_TRUE(f.startUav(u0, 0, "0", f.keys));
  ASSERT_TRUE(f.startUav(u1, 1, "1", f.keys));
  EXPECT_EQ(f.gsd.process.wait(300s), 0) << f.gsd.process.log();
  const json m = json::parse(readFile(dir / "out" / "metrics.json"), nullptr, false);
  ASSERT_FALSE(m.is_discarded());
  EXPECT_EQ(m["state"], "complete") << m.dump();
  EXPECT_EQ(m["fleet_authenticated"], true);
  EXPECT_EQ(m["ises_remaining"], 0);
  EXPECT_GT(m["frames"].get<int>(), 20);
  EXPECT_GT(m["hellos_refused"].get<int>(), 0);
  // The impostor's states and frames for id 0 were refused, one by one, and harmed nobody.
  EXPECT_GT(m["inputs_refused_identity"].get<int>(), 0);
  fs::remove_all(dir);
}

TEST(FleetSecurity, GsdRefusesKeysForFewerUavsThanTheMission) {
  const auto dir = tempDir("fleet_security_short");
  protocol::FleetKeysOptions o;
  o.uavs = 1;
  ASSERT_FALSE(protocol::makeFleetKeys(dir / "keys", o));
  Gsd gsd(dir, kBox, 2, {"--security", (dir / "keys").string()});
  EXPECT_EQ(gsd.process.wait(20s), 2);
  EXPECT_NE(gsd.process.log().find("has 1 UAV identities, the mission expects 2"),
            std::string::npos)
      << gsd.process.log();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gs::testing
