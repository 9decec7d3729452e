// The probes of issue 22, each as a test with real processes: whatever the fault, the
// mission's reported outcome is true — complete only when a live fleet mapped the scene and
// nothing reachable is left, otherwise aborted with the reason — and a fault aimed at one UAV
// (a ghost id, a second process claiming a live id, a forged sequence number) harms nobody.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>

#include "gs/protocol/dds.h"
#include "gsd_fixture.h"

namespace gs::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kBox = (sourceDir() / "sim_clients/scenarios/box_small.yaml").string();

struct Fleet {
  Fleet(const fs::path& dir, int uavs, std::vector<std::string> gsd_args = {},
        const std::string& scenario = kBox)
      : dir(dir), scenario(scenario), gsd(dir, scenario, uavs, std::move(gsd_args)) {}
  bool startUav(Process& p, int id, const std::string& tag, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {(binDir() / "uav-sim").string(),
                                     "--id",
                                     std::to_string(id),
                                     "--scenario",
                                     scenario,
                                     "--domain",
                                     std::to_string(gsd.domain()),
                                     "--partition",
                                     gsd.partition()};
    args.insert(args.end(), extra.begin(), extra.end());
    return p.start(args, dir / ("uav" + tag + ".log"));
  }
  json metrics() const {
    return json::parse(readFile(dir / "out" / "metrics.json"), nullptr, false);
  }
  bool waitForPlanFor(int id, std::chrono::seconds timeout) {
    return gsd.waitForEvent(
        [id](const std::string& t, const json& d) {
          if (t != "plan") return false;
          for (const auto& u : d["uavs"]) {
            if (u["uav"] == id && u["waypoints"].get<int>() > 0) return true;
          }
          return false;
        },
        timeout);
  }
  size_t count(const std::string& type, const std::string& event, int uav) const {
    size_t n = 0;
    for (const auto& [t, d] : gsd.events()) {
      if (t == type && d.value("event", "") == event && d.value("uav", -1) == uav) ++n;
    }
    return n;
  }
  fs::path dir;
  std::string scenario;
  Gsd gsd;
};

// A mission that completed truthfully: complete, nothing reachable left, a surface mapped.
void expectComplete(const json& m) {
  ASSERT_FALSE(m.is_discarded());
  EXPECT_EQ(m["state"], "complete") << m.dump();
  EXPECT_EQ(m["completed"], true);
  EXPECT_EQ(m["ises_remaining"], 0);
  EXPECT_GT(m["frames"].get<int>(), 20);
}

TEST(ChaosOutcome, KillingTheWholeFleetEndsFleetLostNotComplete) {
  const auto dir = tempDir("chaos_all_killed");
  Fleet f(dir, 2, {"--rejoin-timeout", "3"});
  ASSERT_TRUE(f.gsd.ok()) << f.gsd.process.log();
  f.gsd.collectEvents();
  Process u0, u1;
  ASSERT_TRUE(f.startUav(u0, 0, "0") && f.startUav(u1, 1, "1"));
  ASSERT_TRUE(f.waitForPlanFor(0, 60s)) << f.gsd.process.log();
  u0.kill(SIGKILL);
  u1.kill(SIGKILL);
  EXPECT_EQ(f.gsd.process.wait(60s), 3) << f.gsd.process.log();
  const json m = f.metrics();
  ASSERT_FALSE(m.is_discarded());
  EXPECT_EQ(m["state"], "aborted");
  EXPECT_EQ(m["completed"], false);
  EXPECT_NE(m["end_reason"].get<std::string>().find("fleet lost"), std::string::npos) << m.dump();
  fs::remove_all(dir);
}

TEST(ChaosOutcome, AFleetThatRejoinsInTimeCompletes) {
  const auto dir = tempDir("chaos_rejoin");
  Fleet f(dir, 1, {"--rejoin-timeout", "60"});
  ASSERT_TRUE(f.gsd.ok()) << f.gsd.process.log();
  f.gsd.collectEvents();
  Process first, again;
  ASSERT_TRUE(f.startUav(first, 0, "0"));
  ASSERT_TRUE(f.waitForPlanFor(0, 60s)) << f.gsd.process.log();
  first.kill(SIGKILL);
  ASSERT_TRUE(f.gsd.waitForEvent(
      [](const std::string& t, const json& d) { return t == "uav" && d["event"] == "lost"; }, 30s));
  ASSERT_TRUE(f.startUav(again, 0, "0b"));
  EXPECT_EQ(f.gsd.process.wait(300s), 0) << f.gsd.process.log();
  expectComplete(f.metrics());
  fs::remove_all(dir);
}

TEST(ChaosOutcome, ARestartedUavResumesWhereItWasAndItsDistanceAddsUp) {
  const auto dir = tempDir("chaos_resume_uav");
  // Short steps: the mission lasts long enough in wall time to be killed in the middle.
  Fleet f(dir, 1, {"--rejoin-timeout", "60", "--step", "0.02"});
  ASSERT_TRUE(f.gsd.ok()) << f.gsd.process.log();
  f.gsd.collectEvents();
  const std::string state = (dir / "uav0.state").string();
  Process first, again;
  ASSERT_TRUE(f.startUav(first, 0, "0", {"--state-file", state}));
  ASSERT_TRUE(f.waitForPlanFor(0, 60s)) << f.gsd.process.log();
  // Fly a little of the plan, then kill: by what the UAV saved, not by wall time (a faster
  // station once finished the whole mission inside a fixed sleep).
  for (int i = 0; i < 3000 && f.gsd.process.running(); ++i) {
    const json s = json::parse(fs::exists(state) ? readFile(state) : "", nullptr, false);
    if (s.is_object() && s.value("distance_flown_m", 0.0) > 1.0) break;
    std::this_thread::sleep_for(5ms);
  }
  first.kill(SIGKILL);
  ASSERT_TRUE(fs::exists(state));
  const json saved = json::parse(readFile(state), nullptr, false);
  ASSERT_FALSE(saved.is_discarded());
  ASSERT_GT(saved["distance_flown_m"].get<double>(), 0.1) << saved.dump();
  ASSERT_TRUE(f.gsd.process.running()) << "the mission ended before the kill";
  // box_small's UAV 0 starts at (-5.5, -5.5, 1.5): resuming there would be a jump.
  const double from_start =
      std::hypot(saved["x"].get<double>() + 5.5, saved["y"].get<double>() + 5.5,
                 saved["z"].get<double>() - 1.5);
  if (from_start < 0.6) GTEST_SKIP() << "killed " << from_start << " m from the start: too early";
  ASSERT_TRUE(f.gsd.waitForEvent(
      [](const std::string& t, const json& d) { return t == "uav" && d["event"] == "lost"; }, 30s));
  ASSERT_TRUE(f.startUav(again, 0, "0b", {"--state-file", state}));
  EXPECT_EQ(f.gsd.process.wait(300s), 0) << f.gsd.process.log();
  const json m = f.metrics();
  expectComplete(m);
  // It came back where it was killed, not at its scenario start ("registered at (x, y, z)").
  const std::string log = readFile(dir / "uav0b.log");
  const auto at = log.find("registered at (");
  ASSERT_NE(at, std::string::npos) << log;
  double x = 0, y = 0, z = 0;
  ASSERT_EQ(std::sscanf(log.c_str() + at, "registered at (%lf, %lf, %lf)", &x, &y, &z), 3);
  EXPECT_LT(std::hypot(x - saved["x"].get<double>(), y - saved["y"].get<double>(),
                       z - saved["z"].get<double>()),
            0.1)
      << log;
  // Its distance adds up: the station's figure includes what it flew before the restart.
  const double total = m["path_length_per_uav_m"]["0"].get<double>();
  EXPECT_GT(total, saved["distance_flown_m"].get<double>() + 0.1) << m.dump();
  fs::remove_all(dir);
}

// Kills gsd -9 mid-mission, resumes it with --resume and the same `extra` arguments, and
// checks the mission completes truthfully and no frame went missing. Returns the resumed
// station's log.
std::string killAndResume(const std::string& name, const std::vector<std::string>& extra) {
  const auto dir = tempDir(name);
  std::vector<std::string> first_args = {"--lost-timeout", "10", "--step", "0.05"};
  first_args.insert(first_args.end(), extra.begin(), extra.end());
  // Same number of extra arguments: the same DDS domain and partition for both stations.
  auto first = std::make_unique<Fleet>(dir, 2, first_args);
  EXPECT_TRUE(first->gsd.ok()) << first->gsd.process.log();
  first->gsd.collectEvents();
  Process u0, u1;
  EXPECT_TRUE(first->startUav(u0, 0, "0") && first->startUav(u1, 1, "1"));
  EXPECT_TRUE(first->waitForPlanFor(1, 60s)) << first->gsd.process.log();
  // Kill in the middle of the mission by its sim time (box_small ends near 60 s), not after a
  // fixed wall time, which a faster station outruns.
  for (int i = 0; i < 3000 && first->gsd.process.running(); ++i) {
    const json s = first->gsd.get("/api/v1/status");
    if (s.is_object() && s.value("sim_time_s", 0.0) > 15.0) break;
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(first->gsd.process.running()) << "the mission ended before the kill";
  const json before = first->gsd.get("/api/v1/status");
  first->gsd.process.kill(SIGKILL);
  const auto frames_before = before.value("frames_integrated", 0);
  EXPECT_GT(frames_before, 0) << before.dump();
  EXPECT_TRUE(fs::exists(dir / "out" / "journal"));
  // The outputs refreshed at a map checkpoint are whole files; map.gsmap is the checkpoint's map
  // file linked, so it holds whole blocks: a 92-byte header, 4108 bytes per block, a checksum.
  if (fs::exists(dir / "out" / "map.gsmap")) {
    const std::string map = readFile(dir / "out" / "map.gsmap");
    EXPECT_EQ(map.rfind("GSTSDF", 0), 0u);
    EXPECT_GT(map.size(), 100u);
    EXPECT_EQ((map.size() - 100) % 4108, 0u) << map.size();
  }

  std::vector<std::string> resume_args = {"--resume", "--lost-timeout=10", "--step", "0.05"};
  resume_args.insert(resume_args.end(), extra.begin(), extra.end());
  Gsd resumed(dir, kBox, 2, resume_args);
  EXPECT_TRUE(resumed.ok()) << resumed.process.log();
  EXPECT_EQ(resumed.domain(), first->gsd.domain());
  EXPECT_EQ(resumed.process.wait(300s), 0) << resumed.process.log();
  const std::string log = resumed.process.log();
  const auto at = log.find("resumed: ");
  EXPECT_NE(at, std::string::npos) << log;
  if (at != std::string::npos) {
    EXPECT_GE(std::stoi(log.substr(at + 9)), frames_before) << log.substr(at, 160);
  }
  expectComplete(first->metrics());
  EXPECT_EQ(u0.wait(30s), 0) << u0.log();
  EXPECT_EQ(u1.wait(30s), 0) << u1.log();
  EXPECT_NE(u0.log().find("the station restarted"), std::string::npos) << u0.log();
  // What the crashed station had not journaled, the UAVs sent again.
  EXPECT_NE(u0.log().find("unacknowledged frames again"), std::string::npos) << u0.log();
  // No acknowledged frame lost: each UAV numbers its frames 1, 2, ... and the map holds at
  // least as many of its frames as the newest one it was told is journaled.
  const json m = first->metrics();
  for (const auto* u : {&u0, &u1}) {
    const std::string ulog = u->log();
    const std::regex acked("UAV ([0-9]+): mission complete.*acknowledged up to ([0-9]+)");
    std::smatch a;
    if (!std::regex_search(ulog, a, acked)) {
      ADD_FAILURE() << "no 'acknowledged up to' line: " << ulog;
      continue;
    }
    const auto& per = m["frames_per_uav"][a[1].str()];
    EXPECT_GE(per.value("integrated", 0), std::stoi(a[2])) << a[0] << " vs " << per.dump();
    EXPECT_EQ(per.value("integrated", 0), per.value("last_seq", 0)) << per.dump();  // no gap
  }
  // The counters go on from the checkpoint: no fewer replans than the station had made, but
  // for those of the up to 25 steps after its last checkpoint (made again after the resume).
  EXPECT_GE(m["replans"].get<int>(), before.value("replans", 0) - 25) << before.dump();
  EXPECT_GT(m["replans"].get<int>(), 0);
  // The planner's memory goes with each map checkpoint.
  const json cp = json::parse(readFile(dir / "out" / "checkpoint.json"), nullptr, false);
  EXPECT_TRUE(cp.is_object());
  if (cp.is_object() && cp.contains("map")) {
    EXPECT_TRUE(cp["planner_memory"].is_object()) << cp.dump();
    EXPECT_TRUE(cp["planner_memory"]["visits"].is_array()) << cp.dump();
  }
  EXPECT_EQ(log.find("planner memory unusable"), std::string::npos) << log;
  fs::remove_all(dir);
  return log;
}

TEST(ChaosOutcome, AStationKilledMidMissionResumesFromItsJournalAndCompletes) {
  const std::string log = killAndResume("chaos_resume_gsd", {"--checkpoint-every", "0"});
  EXPECT_NE(log.find("(0 from the map checkpoint"), std::string::npos) << log;
}

TEST(ChaosOutcome, AResumeStartsFromTheMapCheckpointAndReplaysOnlyTheJournalAfterIt) {
  // A map checkpoint at every clock checkpoint (each 25 steps of 0.05 s).
  const std::string log = killAndResume("chaos_resume_map", {"--checkpoint-every", "0.5"});
  const auto at = log.find("map checkpoint of step ");
  ASSERT_NE(at, std::string::npos) << log;
  const std::regex counts(
      "resumed: ([0-9]+) frames in the map \\(([0-9]+) from the map checkpoint, ([0-9]+) replayed");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, counts)) << log;
  EXPECT_GT(std::stoi(m[2]), 0) << m[0];
  EXPECT_EQ(std::stoi(m[1]), std::stoi(m[2]) + std::stoi(m[3])) << m[0];
}

TEST(ChaosOutcome, UavsStartedSecondsApartAreNotLost) {
  const auto dir = tempDir("chaos_late_start");
  Fleet f(dir, 2, {"--lost-timeout", "3"});
  ASSERT_TRUE(f.gsd.ok()) << f.gsd.process.log();
  f.gsd.collectEvents();
  Process u0, u1;
  ASSERT_TRUE(f.startUav(u0, 0, "0"));
  std::this_thread::sleep_for(6s);  // twice the lost timeout
  ASSERT_TRUE(f.startUav(u1, 1, "1"));
  EXPECT_EQ(f.gsd.process.wait(300s), 0) << f.gsd.process.log();
  expectComplete(f.metrics());
  EXPECT_EQ(f.count("uav", "lost", 0), 0u) << f.gsd.process.log();
  EXPECT_EQ(f.count("uav", "lost", 1), 0u);
  fs::remove_all(dir);
}

TEST(ChaosOutcome, StoppingTheStationForLongerThanTheLeaseLosesNobodyForGood) {
  const auto dir = tempDir("chaos_sigstop");
  Fleet f(dir, 2, {"--lost-timeout", "3"});
  ASSERT_TRUE(f.gsd.ok()) << f.gsd.process.log();
  f.gsd.collectEvents();
  Process u0, u1;
  ASSERT_TRUE(f.startUav(u0, 0, "0") && f.startUav(u1, 1, "1"));
  ASSERT_TRUE(f.waitForPlanFor(1, 60s)) << f.gsd.process.log();
  f.gsd.process.kill(SIGSTOP);
  std::this_thread::sleep_for(5s);  // longer than the 3 s lease and the lost timeout
  f.gsd.process.kill(SIGCONT);
  EXPECT_EQ(f.gsd.process.wait(300s), 0) << f.gsd.process.log();
  const json m = f.metrics();
  expectComplete(m);
  // Whatever the lease said while the station was stopped, both flew to the end.
  EXPECT_EQ(u0.wait(30s), 0) << u0.log();
  EXPECT_EQ(u1.wait(30s), 0) << u1.log();
  fs::remove_all(dir);
}

// Found by scripts/chaos.sh: a UAV stopped (SIGSTOP) at its first plan is lost by its lease;
// the other UAV's next plan was then emptied by the separation check against the lost UAV's
// last plan, and that empty plan counted as "given nothing": "complete" at 37 % coverage with
// 111 ISEs left. A plan the separation check empties is not sent, as one it refuses.
TEST(ChaosOutcome, StoppingAUavAtItsFirstPlanDoesNotCompleteWithWorkLeft) {
  const auto dir = tempDir("chaos_uav_sigstop");
  Fleet f(dir, 2);
  ASSERT_TRUE(f.gsd.ok()) << f.gsd.process.log();
  f.gsd.collectEvents();
  Process u0, u1;
  ASSERT_TRUE(f.startUav(u0, 0, "0") && f.startUav(u1, 1, "1"));
  ASSERT_TRUE(f.waitForPlanFor(0, 60s)) << f.gsd.process.log();
  u0.kill(SIGSTOP);
  std::this_thread::sleep_for(5s);  // longer than the 3 s lease: lost, then back
  u0.kill(SIGCONT);
  EXPECT_EQ(f.gsd.process.wait(300s), 0) << f.gsd.process.log();
  const json m = f.metrics();
  expectComplete(m);
  EXPECT_GT(m["completion_time_s"].get<double>(), 30.0) << m.dump();  // undisturbed: 57.6 s
  fs::remove_all(dir);
}

// A UAV lost on its start spot, 1 m from another (box_small's neighbouring starts): the other
// flies the mission alone, around the lost UAV's spot, to a true end. A chaos run once ended
// such a mission "complete" at 34 % coverage: every plan past the lost UAV was refused, and
// the refusals gave up every ISE. The lost UAV's spot is now a keep-out every leg goes around
// (without it this mission, tried here, flies its plans' stubs until the 900 s limit).
TEST(ChaosOutcome, AUavLostBesideAnotherAtTheStartDoesNotEndTheMissionEarly) {
  const auto dir = tempDir("chaos_lost_beside");
  Fleet f(dir, 2);
  ASSERT_TRUE(f.gsd.ok()) << f.gsd.process.log();
  f.gsd.collectEvents();
  Process u0, u1;
  ASSERT_TRUE(f.startUav(u0, 0, "0") && f.startUav(u1, 1, "1"));
  // At its first frame UAV 1 is still looking around on its start spot, 1 m east of UAV 0,
  // on UAV 0's way to the box.
  ASSERT_TRUE(f.gsd.waitForEvent(
      [](const std::string& t, const json& d) { return t == "frame" && d["uav"] == 1; }, 60s))
      << f.gsd.process.log();
  u1.kill(SIGKILL);
  EXPECT_EQ(f.gsd.process.wait(300s), 0) << f.gsd.process.log();
  const json m = f.metrics();
  expectComplete(m);
  EXPECT_LT(m["path_length_per_uav_m"]["1"].get<double>(), 0.2) << "lost off its start spot";
  // One UAV maps box_small in about 36 frames, leaving a handful unreachable; the early end
  // gave up every ISE.
  EXPECT_LT(m["ises_unreachable"].get<int>(), 20) << m.dump();
  EXPECT_GT(m["frames"].get<int>(), 25) << m.dump();
  EXPECT_EQ(m["separation"]["plans_refused"], 0) << m.dump();
  fs::remove_all(dir);
}

// Writes a hello for `id` from a participant of its own (a ghost, or a second process).
std::shared_ptr<protocol::Participant> sayHello(
    const Gsd& gsd, uint32_t id, std::unique_ptr<protocol::Writer<protocol::UavHello>>* keep) {
  protocol::DdsConfig cfg;
  cfg.domain_id = gsd.domain();
  cfg.partition = gsd.partition();
  auto p = protocol::Participant::create(cfg);
  if (!p.ok()) return nullptr;
  auto w = protocol::Writer<protocol::UavHello>::create(*p);
  if (!w.ok()) return nullptr;
  protocol::UavHello hello;
  hello.uav_id = id;
  hello.camera = {64, 48, 32, 32, 31.5, 23.5, 0.5, 8.0, {}};
  if (w->write(hello)) return nullptr;
  *keep = std::make_unique<protocol::Writer<protocol::UavHello>>(std::move(w).value());
  return *p;
}

double prometheus(const Gsd& gsd, const std::string& name) {
  auto res = gsd.client()->Get("/metrics");
  if (!res) return -1;
  std::istringstream in(res->body);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(name + " ", 0) == 0) return std::stod(line.substr(name.size() + 1));
  }
  return -1;
}

TEST(ChaosOutcome, AGhostIdNeitherStartsTheMissionNorDisturbsTheFleet) {
  const auto dir = tempDir("chaos_ghost");
  Fleet f(dir, 2, {"--start-timeout", "120"});
  ASSERT_TRUE(f.gsd.ok()) << f.gsd.process.log();
  f.gsd.collectEvents();
  Process u0, u1;
  ASSERT_TRUE(f.startUav(u0, 0, "0"));
  std::unique_ptr<protocol::Writer<protocol::UavHello>> ghost_writer;
  auto ghost = sayHello(f.gsd, 200, &ghost_writer);
  ASSERT_TRUE(ghost);
  ASSERT_TRUE(f.gsd.waitForEvent(
      [](const std::string& t, const json& d) { return t == "uav_refused" && d["uav"] == 200; },
      20s))
      << f.gsd.process.log();
  // One real UAV and a ghost: still waiting for the second real one.
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(f.gsd.get("/api/v1/status")["state"], "waiting");
  EXPECT_EQ(f.gsd.get("/api/v1/status")["uavs_registered"], 1);
  EXPECT_EQ(prometheus(f.gsd, "gs_hellos_refused_total"), 1.0);
  ASSERT_TRUE(f.startUav(u1, 1, "1"));
  EXPECT_EQ(f.gsd.process.wait(300s), 0) << f.gsd.process.log();
  expectComplete(f.metrics());
  fs::remove_all(dir);
}

TEST(ChaosOutcome, ASecondProcessClaimingALiveIdIsRefusedAndTheHolderCarriesOn) {
  const auto dir = tempDir("chaos_duplicate");
  Fleet f(dir, 2, {"--lost-timeout", "4"});
  ASSERT_TRUE(f.gsd.ok()) << f.gsd.process.log();
  f.gsd.collectEvents();
  Process u0, u1, impostor;
  ASSERT_TRUE(f.startUav(u0, 0, "0") && f.startUav(u1, 1, "1"));
  ASSERT_TRUE(f.waitForPlanFor(0, 60s)) << f.gsd.process.log();
  ASSERT_TRUE(f.startUav(impostor, 0, "0-impostor"));  // a full uav-sim with --id 0
  ASSERT_TRUE(f.gsd.waitForEvent(
      [](const std::string& t, const json& d) { return t == "uav_refused" && d["uav"] == 0; }, 30s))
      << f.gsd.process.log();
  EXPECT_EQ(f.gsd.process.wait(300s), 0) << f.gsd.process.log();
  impostor.kill(SIGKILL);
  expectComplete(f.metrics());
  EXPECT_EQ(f.count("uav", "lost", 0), 0u) << f.gsd.process.log();
  EXPECT_EQ(f.count("uav", "lost", 1), 0u);
  EXPECT_GT(f.metrics()["inputs_refused_identity"].get<int>(), 0);
  EXPECT_EQ(u0.wait(30s), 0) << u0.log();
  fs::remove_all(dir);
}

TEST(ChaosOutcome, AForgedSequenceNumberIsRefusedAndBlocksNoLaterFrame) {
  const auto dir = tempDir("chaos_seq");
  Fleet f(dir, 1, {"--start-timeout", "120"});
  ASSERT_TRUE(f.gsd.ok()) << f.gsd.process.log();
  f.gsd.collectEvents();
  Process u0;
  ASSERT_TRUE(f.startUav(u0, 0, "0"));
  for (int i = 0; i < 200 && f.gsd.get("/api/v1/uavs").size() != 1; ++i) {
    std::this_thread::sleep_for(50ms);
  }
  const json meta = {{"seq", (uint64_t{1} << 63) - 1},
                     {"T_W_B",
                      {{"translation", {0.0, -4.0, 2.0}},
                       {"rotation", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}}}}};
  const size_t bytes = 2 * 752 * 434;  // box_small's camera is the default 752 x 434
  httplib::MultipartFormDataItems items = {
      {"meta", meta.dump(), "", "application/json"},
      {"depth", std::string(bytes, '\x10'), "d.raw", "application/octet-stream"}};
  auto res = f.gsd.client()->Post("/api/v1/uavs/0/frames",
                                  {{"Authorization", "Bearer " + f.gsd.token}}, items);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400) << res->body;
  EXPECT_EQ(json::parse(res->body)["field"], "seq") << res->body;
  EXPECT_EQ(f.gsd.process.wait(300s), 0) << f.gsd.process.log();
  const json m = f.metrics();
  expectComplete(m);
  EXPECT_EQ(m["frames_rejected"], 1) << m.dump();  // only the forged one
  fs::remove_all(dir);
}

// An ASCII PLY cube of side 2 m centred at (cx, cy, 1).
void writeCube(const fs::path& path, double cx, double cy) {
  std::ofstream out(path);
  out << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
         "property float z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 8; ++i) {
    out << cx + ((i & 1) ? 1 : -1) << ' ' << cy + ((i & 2) ? 1 : -1) << ' ' << ((i & 4) ? 2 : 0)
        << '\n';
  }
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) out << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
}

// A one-UAV scenario over `bounds` (min x y z, max x y z) with a 2 m cube at (cx, cy).
fs::path cubeScenario(const fs::path& dir, double cx, double cy, const std::string& bounds,
                      const std::string& start) {
  writeCube(dir / "cube.ply", cx, cy);
  const fs::path scenario = dir / "cube.yaml";
  std::ofstream(scenario)
      << "name: cube\nscene: {mesh: " << (dir / "cube.ply").string()
      << ", scale: 1.0, up: z}\nbounds: " << bounds
      << "\nmap: {voxel: 0.3, w_th: 0.3, truncation_voxels: 4}\n"
         "camera: {range: [1.0, 6.0], noise: false, smoothing: false}\n"
         "uav: {speed: 1.0, collision_radius: 0.5, sensing_time: 0.5, yaw_rate: 90}\n"
         "planner: {delta_pose: 3.0, d_v: 2.0, d_v_max: 5.0, lambda_tc: 0.3, lambda_ic: 0.03}\n"
         "uavs:\n  - {start: "
      << start << "}\ntimeout: 900\n";
  return scenario;
}

// The structure is 9 m away, beyond the camera's 6 m: the first look around maps only free
// space. The fleet explores the frontiers of the bounds until it sees the cube, then maps it.
TEST(ChaosOutcome, AFleetBeyondCameraRangeOfTheStructureExploresUntilItSeesIt) {
  const auto dir = tempDir("chaos_explore");
  fs::create_directories(dir);
  const fs::path scenario =
      cubeScenario(dir, 8, 0, "{min: [-6, -6, 0], max: [14, 6, 4]}", "[-2, 0, 1.5, 180]");
  Fleet f(dir, 1, {}, scenario.string());
  ASSERT_TRUE(f.gsd.ok()) << f.gsd.process.log();
  Process u0;
  ASSERT_TRUE(f.startUav(u0, 0, "0"));
  EXPECT_EQ(f.gsd.process.wait(240s), 0) << f.gsd.process.log();
  const json m = f.metrics();
  expectComplete(m);
  EXPECT_GT(m["exploration_plans"].get<int>(), 0) << m.dump();
  EXPECT_GT(m["replans"].get<int>(), m["exploration_plans"].get<int>()) << m.dump();
  fs::remove_all(dir);
}

// No surface inside the bounds at all (the scene's cube lies outside them): the fleet explores
// every reachable frontier, then ends aborted with the reason, never complete.
TEST(ChaosOutcome, AFleetWhoseBoundsHoldNoSurfaceExploresThemThenAbortsNoSurfaceFound) {
  const auto dir = tempDir("chaos_no_surface");
  fs::create_directories(dir);
  const fs::path scenario =
      cubeScenario(dir, 40, 40, "{min: [-8, -8, 0], max: [8, 8, 4]}", "[0, 0, 1.5, 0]");
  Fleet f(dir, 1, {}, scenario.string());
  ASSERT_TRUE(f.gsd.ok()) << f.gsd.process.log();
  Process u0;
  ASSERT_TRUE(f.startUav(u0, 0, "0"));
  EXPECT_EQ(f.gsd.process.wait(240s), 3) << f.gsd.process.log();
  const json m = f.metrics();
  ASSERT_FALSE(m.is_discarded());
  EXPECT_EQ(m["state"], "aborted");
  EXPECT_EQ(m["completed"], false);
  EXPECT_NE(m["end_reason"].get<std::string>().find("no surface found"), std::string::npos)
      << m.dump();
  EXPECT_GT(m["exploration_plans"].get<int>(), 1) << m.dump();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gs::testing
