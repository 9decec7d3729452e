// `mission run` end to end: gsd and uav-sim as real processes, evaluation, metrics.json.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mission_run_fixture.h"
#include "process.h"

namespace gs::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// The cells of a Markdown table row "| a | b |" -> {"a", "b"}.
std::vector<std::string> cellsOf(const std::string& row) {
  std::vector<std::string> out;
  std::size_t start = row.find('|');
  while (start != std::string::npos) {
    const std::size_t end = row.find('|', start + 1);
    if (end == std::string::npos) break;
    std::string c = row.substr(start + 1, end - start - 1);
    c.erase(0, c.find_first_not_of(' '));
    c.erase(c.find_last_not_of(' ') + 1);
    out.push_back(c);
    start = end;
  }
  return out;
}

// The Table II rows of `scenario` in table2.md, as cells (not the oracle's table below it).
std::vector<std::vector<std::string>> tableRows(const std::string& table,
                                                const std::string& scenario) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(table);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Oracle (", 0) == 0) break;
    if (line.rfind("| " + scenario + " |", 0) == 0) rows.push_back(cellsOf(line));
  }
  return rows;
}

TEST(MissionRun, TwoUavsCompleteASmallSceneWithEveryMetric) {
  const auto dir = tempDir("mission_two");
  const json m = runMission(dir / "run", 3, 2, {"--coverage-every", "20"});
  ASSERT_FALSE(m.is_discarded());
  for (const char* key :
       {"completion_time_s", "path_length_m", "path_length_per_uav_m", "coverage_pct",
        "error_mean_cm", "error_std_cm", "rmse_cm", "frames", "replans", "planning_ms",
        "wall_time_s", "ises_remaining", "ises_unreachable"}) {
    EXPECT_TRUE(m.contains(key)) << key;
  }
  EXPECT_EQ(m["state"], "complete");
  EXPECT_EQ(m["planning_errors"], 0);  // every round of the mission planned
  // gsd's crash-recovery data is gone once the results are written (--keep-journal keeps it).
  EXPECT_FALSE(fs::exists(dir / "run" / "journal"));
  EXPECT_FALSE(fs::exists(dir / "run" / "checkpoint"));
  {
    // Complete says what it could not reach.
    const std::string reason = m["end_reason"];
    EXPECT_EQ(reason.rfind("no reachable ISE left", 0), 0u) << reason;
    const int unreachable = m["ises_unreachable"];
    const json& why = m["ises_unreachable_by_why"];
    EXPECT_EQ(why["no_pose"].get<int>() + why["no_path"].get<int>() + why["given_up"].get<int>(),
              unreachable)
        << m.dump();
    if (unreachable > 0) {
      EXPECT_NE(reason.find(std::to_string(unreachable) + " ISEs unreachable (" +
                            std::to_string(why["no_pose"].get<int>()) + " no pose"),
                std::string::npos)
          << reason;
    }
  }
  EXPECT_GT(m["completion_time_s"].get<double>(), 0.0);
  EXPECT_GT(m["path_length_m"].get<double>(), 0.0);
  EXPECT_EQ(m["path_length_per_uav_m"].size(), 2u);
  for (const auto& [id, d] : m["path_length_per_uav_m"].items()) EXPECT_GT(d.get<double>(), 0.0);
  EXPECT_GE(m["coverage_pct"].get<double>(), 90.0);
  EXPECT_LT(m["rmse_cm"].get<double>(), 15.0);
  EXPECT_GT(m["frames"].get<int>(), 0);
  EXPECT_GT(m["replans"].get<int>(), 0);
  EXPECT_GT(m["planning_ms"]["max"].get<double>(), 0.0);
  EXPECT_GE(m["planning_ms"]["max"].get<double>(), m["planning_ms"]["mean"].get<double>());
  // Every round's time is spent in some stage: the stages sum to no more than the rounds.
  double stages = 0.0;
  for (const auto& [stage, ms] : m["planning_stage_ms_total"].items()) stages += ms.get<double>();
  EXPECT_GT(stages, 0.0);
  EXPECT_LE(stages, m["planning_ms"]["mean"].get<double>() * m["replans"].get<double>() * 1.001);
  // The clock loop's parts sum to no more than the station's wall time, and planning is in them.
  const json& w = m["clock_wall_s"];
  double parts = 0.0;
  for (const char* k : {"send", "wait_fleet", "settle", "record", "plan", "after"}) {
    ASSERT_TRUE(w.contains(k)) << k;
    EXPECT_GE(w[k].get<double>(), 0.0) << k;
    parts += w[k].get<double>();
  }
  EXPECT_LE(parts, m["wall_time_s"].get<double>() * 1.001);
  EXPECT_GE(w["plan"].get<double>() * 1000.0 * 1.001,
            m["planning_ms"]["mean"].get<double>() * m["replans"].get<double>());
  EXPECT_GT(w["ticks"].get<int>(), 0);
  EXPECT_EQ(m["ises_remaining"], 0);
  // Cautious navigation kept the UAVs a collision radius (0.5 m in box_small.yaml) off the
  // true surface and never through it; the map's surface is noisy, hence the margin.
  ASSERT_TRUE(m["min_clearance_m"].is_number());
  EXPECT_GT(m["min_clearance_m"].get<double>(), 0.8 * 0.5);
  EXPECT_LT(m["min_clearance_m"].get<double>(), 20.0);
  EXPECT_EQ(m["surface_crossings"], 0);
  EXPECT_EQ(m["safe"], true);
  EXPECT_GE(m["time_within_collision_radius_s"].get<double>(), 0.0);
  // The two UAVs' closest approach at equal time, and the scenario's own starts.
  ASSERT_TRUE(m["min_separation_m"].is_number());
  // Kept apart in time: never nearer than 2 × collision radius (box_small: 0.5 m; its starts are
  // exactly 1 m apart), and the station's separation step reports what it did.
  EXPECT_GE(m["min_separation_m"].get<double>(), 1.0 - 1e-6);
  EXPECT_EQ(m["min_separation_at"]["uavs"], json::array({0, 1}));
  EXPECT_EQ(m["separation"]["enabled"], true);
  EXPECT_EQ(m["separation"]["min_separation_m"], 1.5);
  EXPECT_GT(m["separation"]["plans_checked"].get<int>(), 0);
  EXPECT_EQ(m["start_set"], 0);
  EXPECT_EQ(m["starts"], json::parse("[[-5.5, -5.5, 1.5, 45.0], [-4.5, -5.5, 1.5, 45.0]]"));
  // The other outputs exist and the trajectory has both UAVs.
  EXPECT_TRUE(fs::exists(dir / "run" / "mesh.ply"));
  EXPECT_TRUE(fs::exists(dir / "run" / "map.gsmap"));
  // map.bt is left out of the refreshes at map checkpoints, not out of the end.
  EXPECT_GT(fs::file_size(dir / "run" / "map.bt"), 0u);
  const std::string csv = readFile(dir / "run" / "paths.csv");
  EXPECT_EQ(csv.rfind("uav,t,x,y,z,yaw\n", 0), 0u);
  EXPECT_NE(csv.find("\n0,"), std::string::npos);
  EXPECT_NE(csv.find("\n1,"), std::string::npos);
  const std::string timeline = readFile(dir / "run" / "timeline.csv");
  EXPECT_EQ(timeline.rfind("t,ises,ises_unreachable,frames,replans,path_length_m\n", 0), 0u);
  EXPECT_GT(std::count(timeline.begin(), timeline.end(), '\n'), 3);
  // Coverage against sim time: a row per 20 s mesh snapshot, then the final mesh at the
  // completion time, which is the coverage in metrics.json; the snapshots are cleaned up.
  std::istringstream coverage(readFile(dir / "run" / "coverage.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(coverage, line));
  EXPECT_EQ(line, "t,coverage_pct");
  std::vector<std::pair<double, double>> rows;
  while (std::getline(coverage, line)) {
    const auto comma = line.find(',');
    ASSERT_NE(comma, std::string::npos) << line;
    rows.emplace_back(std::stod(line.substr(0, comma)), std::stod(line.substr(comma + 1)));
  }
  ASSERT_GE(rows.size(), 3u);
  EXPECT_DOUBLE_EQ(rows.front().first, 0.0);
  EXPECT_LT(rows.front().second, rows.back().second);
  EXPECT_NEAR(rows.back().first, m["completion_time_s"].get<double>(), 0.1);
  EXPECT_NEAR(rows.back().second, m["coverage_pct"].get<double>(), 1e-3);
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_GT(rows[i].first, rows[i - 1].first);
  EXPECT_FALSE(fs::exists(dir / "run" / "meshes"));
  fs::remove_all(dir);
}

TEST(MissionRun, SameSeedTwiceInLockstepGivesIdenticalResults) {
  const auto dir = tempDir("mission_repro");
  json a = runMission(dir / "a", 11);
  json b = runMission(dir / "b", 11);
  ASSERT_FALSE(a.is_discarded());
  ASSERT_FALSE(b.is_discarded());
  // Wall-clock measurements are the only fields allowed to differ.
  for (json* m : {&a, &b}) {
    for (const char* k : {"wall_time_s", "mission_wall_time_s", "eval_wall_time_s", "planning_ms",
                          "planning_stage_ms_total", "integration_ms", "clock_wall_s"}) {
      m->erase(k);
    }
  }
  EXPECT_EQ(a.dump(2), b.dump(2));
  EXPECT_EQ(readFile(dir / "a" / "mesh.ply"), readFile(dir / "b" / "mesh.ply"));
  EXPECT_EQ(readFile(dir / "a" / "paths.csv"), readFile(dir / "b" / "paths.csv"));
  fs::remove_all(dir);
}

TEST(MissionRun, FreeRunningClockAlsoCompletes) {
  const auto dir = tempDir("mission_free");
  const json m = runMission(dir / "run", 5, 2, {"--free-running"});
  ASSERT_FALSE(m.is_discarded());
  EXPECT_EQ(m["state"], "complete");
  EXPECT_GT(m["frames"].get<int>(), 10);
  EXPECT_GE(m["coverage_pct"].get<double>(), 90.0);
  fs::remove_all(dir);
}

TEST(MissionSweep, RunsTheGridResumesAndWritesTheTables) {
  const auto dir = tempDir("mission_sweep");
  const auto scenario = (sourceDir() / "sim_clients/scenarios/box_small.yaml").string();
  const std::vector<std::string> args = {(binDir() / "mission").string(),
                                         "sweep",
                                         "--scenarios",
                                         scenario,
                                         "--uavs",
                                         "1,2",
                                         "--planners",
                                         "tsga,nnb",
                                         "--trials",
                                         "1",
                                         "--jobs",
                                         "2",
                                         "--coverage-every",
                                         "20",
                                         "--out",
                                         (dir / "sweep").string()};
  Process first;
  ASSERT_TRUE(first.start(args, dir / "first.log"));
  ASSERT_EQ(first.wait(std::chrono::seconds(400)), 0) << first.log();
  const std::string table2 = readFile(dir / "sweep" / "table2.md");
  EXPECT_NE(table2.find("| box_small | 1 | single | own | 1 |"), std::string::npos) << table2;
  EXPECT_NE(table2.find("| box_small | 2 | tsga | own | 1 |"), std::string::npos) << table2;
  EXPECT_NE(table2.find("| box_small | 2 | nnb | own | 1 |"), std::string::npos) << table2;
  EXPECT_NE(readFile(dir / "sweep" / "table3.md").find("| box_small | 2 | own |"),
            std::string::npos);
  // The oracle ran once for the scenario; every row has a finite mission ÷ oracle ratio > 0.
  ASSERT_TRUE(fs::exists(dir / "sweep" / "box_small-oracle.json"));
  // ...and was flown: the time to its coverage is taken at the level the evaluation gives it.
  const json oracle =
      json::parse(readFile(dir / "sweep" / "box_small-oracle.json"), nullptr, false);
  ASSERT_TRUE(oracle.contains("flown")) << oracle.dump();
  EXPECT_TRUE(fs::exists(dir / "sweep" / "box_small-oracle" / "mesh.ply"));
  EXPECT_NE(table2.find("flown, mapped and evaluated as a mission"), std::string::npos) << table2;
  EXPECT_NE(table2.find("time ÷ oracle"), std::string::npos);
  EXPECT_NE(table2.find("time to the oracle's coverage [s] | that time ÷ oracle | closest "
                        "approach [m] | min separation [m] | runs with crossings |"),
            std::string::npos)
      << table2;
  // Every row: finite mission ÷ oracle ratios > 0, and the cell's safety over its runs.
  const auto table_rows = tableRows(table2, "box_small");
  ASSERT_EQ(table_rows.size(), 3u) << table2;
  for (const auto& r : table_rows) {
    ASSERT_EQ(r.size(), 19u) << table2;
    EXPECT_GT(std::stod(r[12]), 0.0) << table2;
    EXPECT_GT(std::stod(r[13]), 0.0) << table2;
    EXPECT_GT(std::stod(r[16]), 0.0) << table2;  // closest approach to the box
    if (r[1] == "1") {
      EXPECT_EQ(r[17], "—") << table2;  // one UAV: no separation
    } else {
      EXPECT_GT(std::stod(r[17]), 0.0) << table2;
    }
    EXPECT_EQ(r[18], "0 of 1") << table2;
  }
  EXPECT_NE(table2.find("| box_small | 2 |"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "sweep" / "box_small-n2-tsga-t0" / "coverage.csv"));
  const std::string csv = readFile(dir / "sweep" / "runs.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);  // header + 3 runs (one single-UAV)
  EXPECT_EQ(csv.rfind("scenario,uavs,planner,trial,start_set,state,", 0), 0u) << csv;
  EXPECT_NE(csv.find(",wall_time_s,time_to_oracle_coverage_s,min_clearance_m,surface_crossings,"
                     "min_separation_m,safe\n"),
            std::string::npos)
      << csv;
  // Each run reached the oracle's coverage no later than it completed, or never ("nan"), and
  // kept its UAVs off the true surface.
  std::istringstream rows(csv);
  std::string line;
  std::getline(rows, line);
  while (std::getline(rows, line)) {
    std::vector<std::string> f;
    std::istringstream cols(line);
    for (std::string c; std::getline(cols, c, ',');) f.push_back(c);
    ASSERT_EQ(f.size(), 20u) << line;
    EXPECT_EQ(f[4], "0") << line;  // the scenario's own starts
    EXPECT_GT(std::stod(f[16]), 0.0) << line;
    EXPECT_EQ(f[17], "0") << line;
    EXPECT_EQ(f[19], "1") << line;  // safe
    if (f[1] == "1") {
      EXPECT_EQ(f[18], "nan") << line;
    } else {
      EXPECT_GT(std::stod(f[18]), 0.0) << line;
    }
    if (f[15] == "nan") continue;
    EXPECT_GE(std::stod(f[15]), 0.0) << line;
    EXPECT_LE(std::stod(f[15]), std::stod(f[6]) + 1e-6) << line;
  }
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::exists(dir / "sweep" / "box_small_ises.png"));
    EXPECT_TRUE(fs::exists(dir / "sweep" / "box_small_paths_n2_tsga.png"));
    EXPECT_TRUE(fs::exists(dir / "sweep" / "box_small_coverage.png"));
  }
  // A second sweep finds every run done and only aggregates.
  Process second;
  ASSERT_TRUE(second.start(args, dir / "second.log"));
  ASSERT_EQ(second.wait(std::chrono::seconds(60)), 0) << second.log();
  EXPECT_NE(second.log().find("3 already done"), std::string::npos) << second.log();
  EXPECT_EQ(second.log().find("started box_small-oracle.json"), std::string::npos)
      << "a flown oracle is not redone: " << second.log();
  // A run interrupted by a signal is not a result: the next sweep runs it again.
  const fs::path interrupted = dir / "sweep" / "box_small-n2-nnb-t0" / "metrics.json";
  json m = json::parse(readFile(interrupted), nullptr, false);
  ASSERT_FALSE(m.is_discarded());
  m["state"] = "aborted";
  m["end_reason"] = "signal";
  m["completed"] = false;
  std::ofstream(interrupted) << m.dump(2);
  // Nor is a run whose evaluation failed (mission run adds coverage_pct only on success).
  const fs::path unevaluated = dir / "sweep" / "box_small-n2-tsga-t0" / "metrics.json";
  json u = json::parse(readFile(unevaluated), nullptr, false);
  ASSERT_FALSE(u.is_discarded());
  u.erase("coverage_pct");
  std::ofstream(unevaluated) << u.dump(2);
  Process third;
  ASSERT_TRUE(third.start(args, dir / "third.log"));
  ASSERT_EQ(third.wait(std::chrono::seconds(300)), 0) << third.log();
  EXPECT_NE(third.log().find("1 already done"), std::string::npos) << third.log();
  const json redone = json::parse(readFile(interrupted), nullptr, false);
  ASSERT_FALSE(redone.is_discarded());
  EXPECT_EQ(redone["state"], "complete") << redone.dump();
  const json evaluated = json::parse(readFile(unevaluated), nullptr, false);
  ASSERT_FALSE(evaluated.is_discarded());
  EXPECT_TRUE(evaluated.contains("coverage_pct")) << evaluated.dump();
  // Nor is a run cut off mid-mission (gsd killed, the disk full): evaluated, but still
  // "running" in the metrics gsd last wrote.
  json cut = redone;
  cut["state"] = "running";
  std::ofstream(interrupted) << cut.dump(2);
  Process again;
  ASSERT_TRUE(again.start(args, dir / "again.log"));
  ASSERT_EQ(again.wait(std::chrono::seconds(300)), 0) << again.log();
  EXPECT_NE(again.log().find("2 already done"), std::string::npos) << again.log();
  EXPECT_EQ(json::parse(readFile(interrupted), nullptr, false)["state"], "complete");

  // The start-set axis: the scenario's own starts (the run above, done) plus trial 0's own
  // randomized start set, seed 1000 x 1 + 0.
  std::vector<std::string> with_starts = {(binDir() / "mission").string(),
                                          "sweep",
                                          "--scenarios",
                                          scenario,
                                          "--uavs",
                                          "2",
                                          "--planners",
                                          "tsga",
                                          "--start-sets",
                                          "1",
                                          "--coverage-every",
                                          "20",
                                          "--out",
                                          (dir / "sweep").string()};
  Process fourth;
  ASSERT_TRUE(fourth.start(with_starts, dir / "fourth.log"));
  ASSERT_EQ(fourth.wait(std::chrono::seconds(300)), 0) << fourth.log();
  EXPECT_NE(fourth.log().find("2 runs (1 already done"), std::string::npos) << fourth.log();
  const fs::path random_run = dir / "sweep" / "box_small-n2-tsga-t0-s1000";
  const json r = json::parse(readFile(random_run / "metrics.json"), nullptr, false);
  ASSERT_FALSE(r.is_discarded()) << fourth.log();
  EXPECT_EQ(r["start_set"], 1000);
  EXPECT_EQ(r["starts"].size(), 2u);
  EXPECT_TRUE(fs::exists(random_run / "scenario.yaml"));
  const auto random_rows = tableRows(readFile(dir / "sweep" / "table2.md"), "box_small");
  ASSERT_EQ(random_rows.size(), 2u);
  EXPECT_EQ(random_rows[0][3], "own");
  EXPECT_EQ(random_rows[1][3], "random");
  EXPECT_EQ(random_rows[1][4], r["state"] == "complete" ? "1" : "0");
  const std::string csv2 = readFile(dir / "sweep" / "runs.csv");
  EXPECT_NE(csv2.find("\nbox_small,2,tsga,0,1000,"), std::string::npos) << csv2;

  // A run that flew through the ground truth is listed, counted per cell and in runs.csv,
  // and makes the sweep's exit code 5.
  json bad = json::parse(readFile(random_run / "metrics.json"), nullptr, false);
  bad["surface_crossings"] = 2;
  bad["safe"] = false;
  std::ofstream(random_run / "metrics.json") << bad.dump(2);
  Process fifth;
  ASSERT_TRUE(fifth.start(with_starts, dir / "fifth.log"));
  EXPECT_EQ(fifth.wait(std::chrono::seconds(60)), 5) << fifth.log();
  EXPECT_NE(fifth.log().find("UNSAFE, 1 of 2 runs flew through the ground truth:\n  "
                             "box_small-n2-tsga-t0-s1000 (2 crossings)"),
            std::string::npos)
      << fifth.log();
  const auto unsafe_rows = tableRows(readFile(dir / "sweep" / "table2.md"), "box_small");
  ASSERT_EQ(unsafe_rows.size(), 2u);
  EXPECT_EQ(unsafe_rows[0][18], "0 of 1");
  EXPECT_EQ(unsafe_rows[1][18], "1 of 1");
  std::istringstream csv3(readFile(dir / "sweep" / "runs.csv"));
  bool listed = false;
  for (std::string row; std::getline(csv3, row);) {
    if (row.rfind("box_small,2,tsga,0,1000,", 0) != 0) continue;
    std::vector<std::string> f;
    std::istringstream cols(row);
    for (std::string c; std::getline(cols, c, ',');) f.push_back(c);
    ASSERT_EQ(f.size(), 20u) << row;
    EXPECT_EQ(f[17], "2") << row;
    EXPECT_EQ(f[19], "0") << row;
    listed = true;
  }
  EXPECT_TRUE(listed);
  fs::remove_all(dir);
}

// `--start-set K`: the starts drawn from K go into OUT/scenario.yaml, which gsd and the
// UAVs fly from, and into metrics.json; each UAV's first recorded pose is its start.
TEST(MissionRun, RandomizedStartSetIsFlownAndRecorded) {
  const auto dir = tempDir("mission_starts");
  const json m = runMission(dir / "run", 2, 2, {"--start-set", "3"});
  ASSERT_FALSE(m.is_discarded());
  EXPECT_EQ(m["state"], "complete");
  EXPECT_EQ(m["start_set"], 3);
  ASSERT_EQ(m["starts"].size(), 2u);
  const std::string yaml = readFile(dir / "run" / "scenario.yaml");
  for (const auto& s : m["starts"]) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "{start: [%.3f, %.3f, %.3f, %.2f]}", s[0].get<double>(),
                  s[1].get<double>(), s[2].get<double>(), s[3].get<double>());
    EXPECT_NE(yaml.find(buf), std::string::npos) << buf << "\n" << yaml;
  }
  EXPECT_NE(m["starts"][0], json::parse("[-5.5, -5.5, 1.5, 45.0]"));
  std::istringstream paths(readFile(dir / "run" / "paths.csv"));
  std::string line;
  std::getline(paths, line);
  std::vector<bool> seen(2, false);
  while (std::getline(paths, line)) {
    std::vector<double> f;
    std::istringstream cols(line);
    for (std::string c; std::getline(cols, c, ',');) f.push_back(std::stod(c));
    ASSERT_EQ(f.size(), 6u) << line;
    const int uav = static_cast<int>(f[0]);
    if (uav > 1 || seen[uav]) continue;
    seen[uav] = true;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(f[2 + k], m["starts"][uav][k].get<double>(), 1e-3);
  }
  EXPECT_TRUE(seen[0] && seen[1]);
  ASSERT_TRUE(m["min_separation_m"].is_number());
  EXPECT_GE(m["min_separation_m"].get<double>(), 1.0 - 1e-6);  // 2 × collision radius
  EXPECT_EQ(m["safe"], true);
  fs::remove_all(dir);
}

TEST(Oracle, CoversTheSceneAndMoreUavsFinishSooner) {
  const auto dir = tempDir("oracle");
  Process p;
  ASSERT_TRUE(p.start({(binDir() / "gs-oracle").string(), "--scenario",
                       (sourceDir() / "sim_clients/scenarios/box_small.yaml").string(), "--uavs",
                       "1,2,3", "--json"},
                      dir / "oracle.json"));
  ASSERT_EQ(p.wait(std::chrono::seconds(120)), 0) << p.log();
  const json r = json::parse(p.log(), nullptr, false);
  ASSERT_FALSE(r.is_discarded()) << p.log();
  EXPECT_GT(r["viewpoints"].get<int>(), 3);
  EXPECT_GE(r["coverage_of_coverable"].get<double>(), 0.95);
  ASSERT_EQ(r["fleets"].size(), 3u);
  double previous = 1e18;
  for (const auto& f : r["fleets"]) {
    EXPECT_GT(f["path_length_m"].get<double>(), 0.0);
    EXPECT_LT(f["completion_time_s"].get<double>(), previous);
    previous = f["completion_time_s"].get<double>();
  }
  EXPECT_FALSE(r.contains("flown"));  // only with --fly
  fs::remove_all(dir);
}

// Flown: the chosen viewpoints rendered with noise, mapped and evaluated as a mission's mesh.
TEST(Oracle, FlownViewpointsAreMappedAndEvaluatedLikeAMission) {
  const auto dir = tempDir("oracle_fly");
  const auto scenario = (sourceDir() / "sim_clients/scenarios/box_small.yaml").string();
  Process p;
  ASSERT_TRUE(p.start({(binDir() / "gs-oracle").string(), "--scenario", scenario, "--uavs", "1",
                       "--fly", (dir / "fly").string(), "--seed", "7", "--json"},
                      dir / "oracle.json"));
  ASSERT_EQ(p.wait(std::chrono::seconds(120)), 0) << p.log();
  const json r = json::parse(p.log(), nullptr, false);
  ASSERT_FALSE(r.is_discarded()) << p.log();
  ASSERT_TRUE(r.contains("flown")) << r.dump();
  const json& f = r["flown"];
  EXPECT_EQ(f["frames"].get<int>(), r["viewpoints"].get<int>());
  EXPECT_EQ(f["seed"].get<int>(), 7);
  // Its viewpoints cover the box by the oracle's count; the map built from them must show most
  // of it too, with the error of the stereo noise (nonzero) but well under a voxel.
  EXPECT_GT(f["coverage_pct"].get<double>(), 80.0) << f.dump();
  EXPECT_LE(f["coverage_pct"].get<double>(), 100.0);
  EXPECT_GT(f["rmse_cm"].get<double>(), 0.0);
  EXPECT_LT(f["rmse_cm"].get<double>(), 15.0);
  EXPECT_GT(fs::file_size(dir / "fly" / "mesh.ply"), 1000u);
  const json eval = json::parse(readFile(dir / "fly" / "eval.json"), nullptr, false);
  ASSERT_FALSE(eval.is_discarded());
  EXPECT_DOUBLE_EQ(eval["coverage_pct"].get<double>(), f["coverage_pct"].get<double>());
  const std::string csv = readFile(dir / "fly" / "viewpoints.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), r["viewpoints"].get<int>() + 1) << csv;

  // An output directory that cannot be made is a clear error, not a crash.
  std::ofstream(dir / "a_file") << "x";
  Process bad;
  ASSERT_TRUE(bad.start({(binDir() / "gs-oracle").string(), "--scenario", scenario, "--uavs", "1",
                         "--fly", (dir / "a_file" / "fly").string()},
                        dir / "bad.log"));
  EXPECT_EQ(bad.wait(std::chrono::seconds(120)), 1) << bad.log();
  EXPECT_NE(bad.log().find("gs-oracle: --fly: fly: "), std::string::npos) << bad.log();
  fs::remove_all(dir);
}

// A single UAV in front of the statue (no ground in the mesh): its look-around maps only a
// thin disc of free space, from which no valid pose is reachable. It must move and look
// again rather than end the mission at the start (it used to "complete" at 25 s).
TEST(MissionRun, SingleUavOnTheStatueExploresBeyondItsStart) {
  const fs::path scenes = sceneDirWith("liberty_60m.ply");
  if (scenes.empty()) {
    GTEST_SKIP() << "GS_SCENE_DIR lacks liberty_60m.ply (../shared/scenes); skipping";
  }
  const auto dir = tempDir("mission_statue");
  ASSERT_TRUE(writeScenarioWithTimeout("S2_liberty.yaml", 240, dir / "statue.yaml"));
  Process p;
  ASSERT_TRUE(p.start({(binDir() / "mission").string(), "run", "--scenario",
                       (dir / "statue.yaml").string(), "--scene-dir", scenes.string(), "--uavs",
                       "1", "--seed", "1001", "--out", (dir / "o").string(), "--timeout", "300"},
                      dir / "log"));
  const int rc = p.wait(std::chrono::seconds(360));
  EXPECT_TRUE(rc == 0 || rc == 3) << p.log();
  const json m = json::parse(readFile(dir / "o" / "metrics.json"), nullptr, false);
  ASSERT_FALSE(m.is_discarded()) << p.log();
  // Either still exploring at the 240 s limit, or done much later than the start-up sweep.
  if (m["state"] == "complete") {
    EXPECT_GT(m["completion_time_s"].get<double>(), 200.0);
  }
  EXPECT_GT(m["frames"].get<int>(), 60);
  EXPECT_GT(m["path_length_m"].get<double>(), 20.0);
  fs::remove_all(dir);
}

TEST(MissionRun, BadArgumentsFailClearly) {
  const auto dir = tempDir("mission_bad");
  Process p;
  ASSERT_TRUE(p.start({(binDir() / "mission").string(), "run", "--scenario",
                       (sourceDir() / "sim_clients/scenarios/box_small.yaml").string(), "--uavs",
                       "9", "--out", (dir / "o").string()},
                      dir / "log"));
  EXPECT_EQ(p.wait(std::chrono::seconds(30)), 2);
  EXPECT_NE(p.log().find("UAV starts"), std::string::npos) << p.log();
  fs::remove_all(dir);
}

// A mission cut by its sim-time limit ends "aborted" for that reason: the UAVs' exit on the
// station's "aborted" is the end gsd reports, not a UAV failure (it used to be reported as
// "uav-sim 0 failed (exit code 1)").
TEST(MissionRun, SimTimeLimitIsTheReportedEndNotAUavFailure) {
  const auto dir = tempDir("mission_time_limit");
  fs::create_directories(dir);
  ASSERT_TRUE(writeScenarioWithTimeout("box_small.yaml", 15, dir / "short.yaml"));
  Process p;
  ASSERT_TRUE(p.start({(binDir() / "mission").string(), "run", "--scenario",
                       (dir / "short.yaml").string(), "--uavs", "2", "--out", (dir / "o").string()},
                      dir / "log"));
  EXPECT_EQ(p.wait(std::chrono::seconds(120)), 3) << p.log();
  const json m = json::parse(readFile(dir / "o" / "metrics.json"), nullptr, false);
  ASSERT_FALSE(m.is_discarded()) << p.log();
  EXPECT_EQ(m["state"], "aborted");
  EXPECT_EQ(m["end_reason"], "sim-time limit reached") << p.log();
  fs::remove_all(dir);
}

// A scenario whose mesh file is missing: every uav-sim fails at start. `mission run` ends the
// run at once (not after its wait for the fleet) with that process's error as the reason.
TEST(MissionRun, AChildThatFailsEndsTheRunAtOnceWithItsError) {
  const auto dir = tempDir("mission_child_fails");
  fs::create_directories(dir);
  std::ofstream(dir / "missing.yaml")
      << "name: missing_mesh\nscene: {mesh: " << (dir / "none.ply").string()
      << ", scale: 1.0, up: z}\nbounds: {min: [-8, -8, 0], max: [8, 8, 4]}\n"
         "uavs:\n  - {start: [0, 0, 1.5, 0]}\n";
  Process p;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(p.start(
      {(binDir() / "mission").string(), "run", "--scenario", (dir / "missing.yaml").string(),
       "--uavs", "1", "--out", (dir / "o").string(), "--no-security"},
      dir / "log"));
  EXPECT_EQ(p.wait(std::chrono::seconds(60)), 3) << p.log();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(30));
  const json m = json::parse(readFile(dir / "o" / "metrics.json"), nullptr, false);
  ASSERT_FALSE(m.is_discarded()) << p.log();
  EXPECT_EQ(m["state"], "aborted");
  const std::string reason = m["end_reason"];
  EXPECT_NE(reason.find("uav-sim 0 failed"), std::string::npos) << reason;
  EXPECT_NE(reason.find("none.ply"), std::string::npos) << reason;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gs::testing
