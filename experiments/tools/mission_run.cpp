// Project headers first: they pull in Eigen, which must not see the POSIX and httplib macros.
#include "mission_run.h"
#include "gs/experiments/mission_safety.h"
#include "gs/protocol/fleet_keys.h"
#include "gs/protocol/scenario.h"
#include "gs/sim/scenes.h"
#include "mission_eval.h"
#include "mission_processes.h"

#include <httplib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <thread>

namespace gs::experiments {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

int runMission(RunOptions opt) {
  auto scenario = protocol::loadScenario(opt.scenario_file);
  if (!scenario) {
    std::cerr << "mission: " << scenario.error().message() << "\n";
    return 2;
  }
  if (opt.uavs < 1 || opt.uavs > 64) {
    std::cerr << "mission: --uavs must be in [1, 64]\n";
    return 2;
  }
  if (opt.start_set == 0 && static_cast<size_t>(opt.uavs) > scenario->uavs.size()) {
    std::cerr << "mission: the scenario has " << scenario->uavs.size() << " UAV starts, "
              << opt.uavs << " requested (or draw them: --start-set K)\n";
    return 2;
  }
  const fs::path out = fs::absolute(opt.out_dir);
  const fs::path logs = out / "logs";
  std::error_code ec;
  fs::create_directories(logs, ec);
  if (ec) {
    std::cerr << "mission: cannot create " << logs << ": " << ec.message() << "\n";
    return 2;
  }
  const fs::path bin = selfDir();
  for (const char* tool : {"gsd", "uav-sim"}) {
    if (!fs::exists(bin / tool)) {
      std::cerr << "mission: " << (bin / tool) << " not found (build all targets)\n";
      return 2;
    }
  }
  // A domain and partition of its own, so that parallel runs never hear each other.
  std::random_device rd;
  const uint32_t domain = opt.domain >= 0 ? static_cast<uint32_t>(opt.domain)
                                          : 1 + (static_cast<uint32_t>(getpid()) ^ rd()) % 230;
  const std::string partition = "mission-" + std::to_string(getpid()) + "-" + randomHex(6);
  const std::string token = randomHex(24);
  std::string scen_abs = fs::absolute(opt.scenario_file).string();
  // The ground truth, loaded before the mission only when the starts are drawn on it.
  std::optional<sim::TriangleMesh> gt_mesh;
  std::vector<protocol::UavStartSpec> starts(
      scenario->uavs.begin(),
      scenario->uavs.begin() + std::min<size_t>(opt.uavs, scenario->uavs.size()));
  if (opt.start_set > 0) {
    auto gt = sim::loadScene(*scenario, opt.scene_dir);
    if (!gt) {
      std::cerr << "mission: --start-set needs the ground truth: " << gt.error().message() << "\n";
      return 2;
    }
    gt_mesh = std::move(gt).value();
    scen_abs = writeStartSet(*scenario, opt.scenario_file, *gt_mesh, opt.scene_dir, opt.start_set,
                             opt.uavs, out, starts);
    if (scen_abs.empty()) return 2;
    std::cout << "mission: start set " << opt.start_set << " in " << scen_abs << std::endl;
  } else {
    fs::remove(out / "scenario.yaml", ec);  // a start set's copy from an earlier run here
  }

  // Secure by default: a fleet of its own for this run, allowed on this run's partition only.
  if (!opt.no_security && opt.security_dir.empty()) {
    const fs::path keys = out / "keys";
    fs::remove_all(keys, ec);
    protocol::FleetKeysOptions ko;
    ko.uavs = static_cast<uint32_t>(opt.uavs);
    ko.partition = partition;
    ko.domain_min = ko.domain_max = domain;
    ko.validity_days = 2;
    if (auto e = protocol::makeFleetKeys(keys, ko)) {
      std::cerr << "mission: fleet keys: " << e->message() << "\n";
      return 2;
    }
    opt.security_dir = keys.string();
  }
  const fs::path token_file = out / "rest-token";
  if (!writeTokenFile(token_file, token)) {
    std::cerr << "mission: cannot write " << token_file << "\n";
    return 2;
  }
  std::vector<Child> children;
  children.push_back(Child{"gsd", -1, false, 0, {}});
  std::vector<std::string> gsd_args = {(bin / "gsd").string(),
                                       "--config",
                                       scen_abs,
                                       "--uavs",
                                       std::to_string(opt.uavs),
                                       "--planner",
                                       opt.planner,
                                       "--seed",
                                       std::to_string(opt.seed),
                                       "--domain",
                                       std::to_string(domain),
                                       "--partition",
                                       partition,
                                       "--out",
                                       out.string(),
                                       "--http",
                                       opt.http,
                                       "--token-from",
                                       token_file.string(),
                                       "--step",
                                       fmt(opt.step, 4)};
  if (!opt.security_dir.empty()) gsd_args.insert(gsd_args.end(), {"--security", opt.security_dir});
  if (opt.free_running || opt.ros2) gsd_args.push_back("--free-running");
  if (opt.ros2) gsd_args.push_back("--ros2");
  if (opt.charge) gsd_args.push_back("--charge-planning-time");
  if (opt.linger > 0) gsd_args.insert(gsd_args.end(), {"--linger", fmt(opt.linger, 1)});
  if (opt.coverage_every > 0)
    gsd_args.insert(gsd_args.end(), {"--mesh-every", fmt(opt.coverage_every, 1)});
  if (!spawnChild(children[0], gsd_args, logs / "gsd.log")) return 1;
  const int port = waitForPort(logs / "gsd.log", children[0], std::chrono::seconds(20));
  if (port <= 0) {
    poll(children[0]);
    std::cerr << "mission: gsd did not start (see " << (logs / "gsd.log") << ")\n";
    stopAll(children, std::chrono::seconds(2));
    return 1;
  }
  const std::string host = opt.http.substr(0, opt.http.rfind(':'));
  if (opt.ros2) {
    std::cout << "mission: ROS 2 topics on DDS domain " << domain << " (ROS_DOMAIN_ID=" << domain
              << (opt.security_dir.empty() ? ")"
                                           : "; DDS Security on: only the fleet's keys may join)")
              << std::endl;
  }
  std::cout << "mission: dashboard http://" << host << ":" << port << "/  (token " << token
            << ")\nmission: logs in " << logs.string() << std::endl;
  for (int i = 0; i < opt.uavs; ++i) {
    children.push_back(Child{"uav-sim " + std::to_string(i), -1, false, 0, {}});
    std::vector<std::string> a = {(bin / "uav-sim").string(),
                                  "--id",
                                  std::to_string(i),
                                  "--scenario",
                                  scen_abs,
                                  "--domain",
                                  std::to_string(domain),
                                  "--partition",
                                  partition,
                                  "--seed",
                                  std::to_string(opt.seed)};
    if (!opt.scene_dir.empty())
      a.insert(a.end(), {"--scene-dir", fs::absolute(opt.scene_dir).string()});
    if (!opt.security_dir.empty()) a.insert(a.end(), {"--security", opt.security_dir});
    if (opt.ros2) a.push_back("--ros2");
    if (!spawnChild(children.back(), a, logs / ("uav-" + std::to_string(i) + ".log"))) {
      stopAll(children, std::chrono::seconds(2));
      return 1;
    }
  }

  httplib::Client client(host, port);
  client.set_connection_timeout(1, 0);
  client.set_read_timeout(2, 0);
  const bool tty = isatty(STDOUT_FILENO);
  const auto t0 = Clock::now();
  auto last_line = Clock::now() - std::chrono::seconds(10);
  int rc = 0;
  // A uav-sim that exits with an error (a scene it cannot load, a station it cannot reach)
  // ends the run at once with its error; one killed by a signal is a lost UAV, which gsd
  // handles (its clusters go to the others).
  std::string child_failure;
  while (poll(children[0]) && child_failure.empty()) {
    for (size_t i = 1; i < children.size(); ++i) {
      if (!children[i].running || poll(children[i])) continue;
      const int st = children[i].status;
      // 0: the station said complete, 1: the station said aborted (uav-sim's exit codes): the
      // mission's end, which gsd reports itself. Anything else is the UAV's own failure.
      if (WIFEXITED(st) && (WEXITSTATUS(st) == 0 || WEXITSTATUS(st) == 1)) continue;
      if (WIFEXITED(st)) {
        child_failure = children[i].name + " failed (" + describeExit(children[i]) +
                        "): " + failureLine(children[i].log);
        std::cerr << (tty ? "\n" : "") << "mission: " << child_failure << "; stopping the run"
                  << std::endl;
        break;
      }
      std::cout << (tty ? "\n" : "") << "mission: " << children[i].name << " stopped ("
                << describeExit(children[i]) << "); gsd carries on without it" << std::endl;
    }
    if (!child_failure.empty()) break;
    if (std::chrono::duration<double>(Clock::now() - t0).count() > opt.timeout) {
      std::cerr << (tty ? "\n" : "") << "mission: wall-clock timeout after " << opt.timeout
                << " s; stopping every process\n";
      stopAll(children, std::chrono::seconds(5));
      return 4;
    }
    const auto now = Clock::now();
    if (tty || now - last_line > std::chrono::seconds(5)) {
      if (auto res = client.Get("/api/v1/status"); res && res->status == 200) {
        const auto s = json::parse(res->body, nullptr, false);
        if (!s.is_discarded()) {
          std::string line =
              "[" + s.value("state", "?") + "] t=" + fmt(s.value("sim_time_s", 0.0)) + "s frames " +
              std::to_string(s.value("frames_integrated", 0)) + " ISEs " +
              std::to_string(s.value("ises", 0)) + " uavs " +
              std::to_string(s.value("uavs_active", 0)) + "/" + std::to_string(opt.uavs) +
              " replans " + std::to_string(s.value("replans", 0));
          if (tty) {
            std::cout << "\r" << line << "    " << std::flush;
          } else {
            std::cout << line << std::endl;
          }
          last_line = now;
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(tty ? 250 : 100));
  }
  if (tty) std::cout << "\n";
  stopAll(children, std::chrono::seconds(10));
  const bool gsd_ok = WIFEXITED(children[0].status) && WEXITSTATUS(children[0].status) == 0;
  if (!child_failure.empty()) {
    rc = 3;
  } else if (!gsd_ok) {
    std::cerr << "mission: gsd " << describeExit(children[0])
              << (WIFEXITED(children[0].status) && WEXITSTATUS(children[0].status) == 3
                      ? " (mission aborted)"
                      : "")
              << "; see " << (logs / "gsd.log") << "\n";
    rc = 3;
  }

  json metrics;
  {
    std::ifstream in(out / "metrics.json");
    metrics = json::parse(in, nullptr, false);
  }
  if (metrics.is_discarded()) {
    std::cerr << "mission: gsd wrote no metrics.json\n";
    return rc ? rc : 1;
  }
  if (!child_failure.empty()) {
    // gsd was stopped because of it: the run's outcome is that failure, not "stopped".
    metrics["state"] = "aborted";
    metrics["completed"] = false;
    metrics["end_reason"] = child_failure;
  }
  if (!opt.no_eval) {
    evaluateOutputs(*scenario, opt.scene_dir, opt.seed, opt.coverage_every, out, std::move(gt_mesh),
                    metrics);
  }
  writeSeparation(out, metrics);
  recordStarts(metrics, opt.start_set, starts);
  metrics["scenario"] = scenario->name;
  metrics["mission_wall_time_s"] = std::chrono::duration<double>(Clock::now() - t0).count();
  std::ofstream(out / "metrics.json") << metrics.dump(2) << "\n";
  if (!opt.keep_journal) {
    // The mission is over and its results are written: the frames journaled for a resume are
    // not a result (a sweep of S2 runs would otherwise fill the disk, 2 GB a run).
    std::error_code ec;
    for (const char* d : {"journal", "checkpoint"}) std::filesystem::remove_all(out / d, ec);
  }
  printSummary(metrics, *scenario, opt.uavs, opt.planner, out);
  return missionExitCode(rc, metrics);
}

}  // namespace gs::experiments
