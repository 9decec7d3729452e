// `mission sweep`: the experiment grid (scenarios × fleet sizes × planners × trials, each
// trial with the scenario's own starts and optionally randomized start sets) as `mission run`
// child processes, at most J at once, resumable, then aggregated (mission_sweep_tables.cpp)
// into the paper's Table II / III layout (mean ± std) and a CSV of every run.
#include "gs/experiments/mission_safety.h"
#include "mission_sweep_internal.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

extern char** environ;

namespace gs::experiments {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Trial t runs with seed kFirstSeed + t; the oracle is flown with the first trial's seed.
constexpr int kFirstSeed = 1000;

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

bool finished(const fs::path& dir) {
  std::ifstream in(dir / "metrics.json");
  if (!in) return false;
  const json m = json::parse(in, nullptr, false);
  // `mission run` adds coverage_pct once the evaluation succeeded: without it the run failed.
  if (m.is_discarded() || !m.contains("state") || !m.contains("coverage_pct")) return false;
  // A run cut off mid-mission (its gsd killed, the disk full) left the state it last wrote.
  const std::string state = m.value("state", "");
  if (state != "complete" && state != "aborted") return false;
  // A run stopped by a person (Ctrl-C of the sweep, a stop over REST) says nothing about the
  // planner: it is redone. Any other end, a time limit or lost UAVs included, is a result.
  if (m.value("state", "") == "aborted") {
    const std::string reason = m.value("end_reason", "");
    if (reason == "signal" || reason == "stopped over REST" || reason == "stopped") return false;
  }
  return true;
}

// PNG plots with gnuplot (Debian gnuplot-nox), when it is installed: ISEs left against sim
// time for every fleet size and planner (first trial), and top views of the flown paths.
void writePlots(const fs::path& out, const std::vector<SweepCell>& cells) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    std::cout << "sweep: gnuplot not found, no plots (apt-get install gnuplot-nox)" << std::endl;
    return;
  }
  std::map<std::string, std::vector<const SweepCell*>> by_scenario;
  for (const auto& c : cells) {
    if (c.trial == 0 && c.start_set == 0 && fs::exists(c.dir / "timeline.csv"))
      by_scenario[c.label].push_back(&c);
  }
  for (const auto& [label, runs] : by_scenario) {
    std::ofstream gp(out / (label + "_plots.gp"));
    gp << "set terminal pngcairo size 900,560 noenhanced\nset datafile separator ','\nset key "
          "autotitle "
          "columnhead\nset grid\n";
    gp << "set output '" << (out / (label + "_ises.png")).string() << "'\n"
       << "set title 'ISEs left against sim time: " << label << "'\n"
       << "set xlabel 'sim time [s]'\nset ylabel 'ISEs'\nplot ";
    for (size_t i = 0; i < runs.size(); ++i) {
      gp << (i ? ", " : "") << "'" << (runs[i]->dir / "timeline.csv").string()
         << "' using 1:2 with lines lw 2 title '" << runs[i]->uavs << " UAV " << runs[i]->planner
         << "'";
    }
    gp << "\n";
    gp << "set output '" << (out / (label + "_coverage.png")).string() << "'\n"
       << "set title 'Surface coverage against sim time: " << label << "'\n"
       << "set xlabel 'sim time [s]'\nset ylabel 'coverage [%]'\nset yrange [0:100]\nplot ";
    bool first = true;
    for (const SweepCell* c : runs) {
      if (!fs::exists(c->dir / "coverage.csv")) continue;
      gp << (first ? "" : ", ") << "'" << (c->dir / "coverage.csv").string()
         << "' using 1:2 with linespoints lw 2 title '" << c->uavs << " UAV " << c->planner << "'";
      first = false;
    }
    if (first) gp << "NaN notitle";
    gp << "\nset autoscale y\n";
    for (const SweepCell* c : runs) {
      if (c->uavs < 2 || !fs::exists(c->dir / "paths.csv")) continue;
      gp << "set output '"
         << (out / (label + "_paths_n" + std::to_string(c->uavs) + "_" + c->planner + ".png"))
                .string()
         << "'\nset title 'Top view of the flown paths: " << label << ", " << c->uavs << " UAVs, "
         << c->planner << "'\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\n"
         << "plot for [u=0:" << c->uavs - 1 << "] '" << (c->dir / "paths.csv").string()
         << "' using ($1==u ? $3 : 1/0):4 with points pt 7 ps 0.4 title sprintf('UAV %d', u)\n"
         << "set size noratio\n";
    }
    gp.close();
    const std::string cmd = "gnuplot '" + (out / (label + "_plots.gp")).string() + "' 2>&1";
    if (std::system(cmd.c_str()) != 0) std::cout << "sweep: gnuplot failed for " << label << "\n";
  }
}

// One child process of the sweep: stdout and stderr go to `log`; on success the log is
// renamed to `keep_as` when that is set (the oracle's JSON), else left where it is.
struct Job {
  std::string name;
  std::vector<std::string> args;
  fs::path log;
  fs::path keep_as;
};

fs::path oracleFile(const fs::path& out, const std::string& label) {
  return out / (label + "-oracle.json");
}

// Runs the jobs, at most `parallel` at once; returns how many failed. `mission run` exit 3
// (the mission ended without completing) and 5 (a UAV flew through the ground truth) are
// results, not failures.
size_t runJobs(std::vector<Job>& jobs, int parallel) {
  std::vector<std::pair<pid_t, const Job*>> running;
  size_t next = 0, failed = 0;
  auto reapOne = [&] {
    int st = 0;
    const pid_t r = waitpid(-1, &st, 0);
    if (r == -1 && errno == ECHILD) {  // our children are gone without a status: failed
      failed += running.size();
      running.clear();
      return;
    }
    for (auto it = running.begin(); it != running.end(); ++it) {
      if (it->first != r) continue;
      const int code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
      const bool ok = code == 0 || code == 3 || code == kExitUnsafe;
      if (ok && !it->second->keep_as.empty()) {
        std::error_code ec;
        fs::rename(it->second->log, it->second->keep_as, ec);
      }
      std::cout << "sweep: " << it->second->name
                << (code == kExitUnsafe ? " done, UNSAFE (surface crossings)"
                                        : (ok ? " done" : " FAILED"))
                << std::endl;
      failed += ok ? 0 : 1;
      running.erase(it);
      return;
    }
  };
  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && static_cast<int>(running.size()) < parallel) {
      Job& job = jobs[next++];
      std::vector<char*> argv;
      for (auto& a : job.args) argv.push_back(a.data());
      argv.push_back(nullptr);
      posix_spawn_file_actions_t fa;
      posix_spawn_file_actions_init(&fa);
      const std::string log = job.log.string();
      posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (job.keep_as.empty()) posix_spawn_file_actions_adddup2(&fa, 1, 2);
      pid_t pid = -1;
      if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) == 0) {
        running.emplace_back(pid, &job);
        std::cout << "sweep: started " << job.name << std::endl;
      } else {
        std::cout << "sweep: cannot start " << argv[0] << std::endl;
        ++failed;
      }
      posix_spawn_file_actions_destroy(&fa);
    }
    if (!running.empty()) reapOne();
  }
  return failed;
}

SweepOracle loadOracle(const fs::path& file) {
  SweepOracle out;
  std::ifstream in(file);
  const json j = in ? json::parse(in, nullptr, false) : json();
  if (j.is_discarded() || !j.is_object() || !j.contains("fleets")) return out;
  if (j.contains("coverage_of_coverable") && j["coverage_of_coverable"].is_number()) {
    const double c = 100.0 * j["coverage_of_coverable"].get<double>();
    if (c > 0.0 && c <= 100.0) out.coverage_pct = c;
  }
  if (j.contains("flown") && j["flown"].is_object() && j["flown"].contains("coverage_pct") &&
      j["flown"]["coverage_pct"].is_number()) {
    const double c = j["flown"]["coverage_pct"].get<double>();
    if (c > 0.0 && c <= 100.0) out.flown_coverage_pct = c;
  }
  for (const auto& f : j["fleets"]) {
    if (f.contains("uavs") && f.contains("completion_time_s") && f.contains("path_length_m")) {
      out.fleets[f["uavs"].get<int>()] = {f["completion_time_s"].get<double>(),
                                          f["path_length_m"].get<double>()};
    }
  }
  return out;
}

}  // namespace

int runSweep(const SweepOptions& opt) {
  const auto scenarios = split(opt.scenarios);
  std::vector<int> fleet;
  for (const auto& u : split(opt.uavs)) {
    try {
      fleet.push_back(std::stoi(u));
    } catch (const std::exception&) {
      std::cerr << "mission sweep: --uavs wants a comma list of integers\n";
      return 2;
    }
  }
  const auto planners = split(opt.planners);
  for (const auto& p : planners) {
    if (p != "tsga" && p != "nnb") {
      std::cerr << "mission sweep: unknown planner '" << p << "'\n";
      return 2;
    }
  }
  if (scenarios.empty() || fleet.empty() || planners.empty() || opt.trials < 1 || opt.jobs < 1) {
    std::cerr << "mission sweep: empty grid\n";
    return 2;
  }
  if (opt.start_sets < 0) {
    std::cerr << "mission sweep: --start-sets must be >= 0\n";
    return 2;
  }
  std::vector<SweepCell> cells;
  for (const auto& s : scenarios) {
    if (!fs::exists(s)) {
      std::cerr << "mission sweep: scenario " << s << " not found\n";
      return 2;
    }
    for (int n : fleet) {
      for (const auto& p : planners) {
        // One UAV is the single-UAV planner whatever the fleet planner: run it once.
        if (n == 1 && p != planners.front()) continue;
        for (int t = 0; t < opt.trials; ++t) {
          const std::string label = fs::path(s).stem().string();
          const std::string planner = n == 1 ? "tsga" : p;
          const std::string name =
              label + "-n" + std::to_string(n) + "-" + planner + "-t" + std::to_string(t);
          // The scenario's own starts (the run directory of sweeps without start sets), then
          // the trial's randomized start sets: seed * K + j, each seed its own.
          cells.push_back({s, label, n, planner, t, 0, opt.out / name});
          for (int j = 0; j < opt.start_sets; ++j) {
            const std::uint64_t set =
                static_cast<std::uint64_t>(kFirstSeed + t) * opt.start_sets + j;
            cells.push_back(
                {s, label, n, planner, t, set, opt.out / (name + "-s" + std::to_string(set))});
          }
        }
      }
    }
  }

  // Every job not finished yet: the known-map oracle of each scenario (stdout = its JSON,
  // kept only if it succeeds), then the missions. At most J at once.
  std::vector<Job> jobs;
  const fs::path oracle_bin = opt.self.parent_path() / "gs-oracle";
  for (const auto& s : scenarios) {
    const fs::path file = oracleFile(opt.out, fs::path(s).stem().string());
    // An oracle from before --fly existed is redone (seconds) so that it is evaluated too.
    if (!opt.oracle || std::isfinite(loadOracle(file).flown_coverage_pct)) continue;
    const std::string fly_dir = (opt.out / (fs::path(s).stem().string() + "-oracle")).string();
    std::vector<std::string> args = {
        oracle_bin.string(),        "--scenario", s, "--uavs", opt.uavs, "--fly", fly_dir, "--seed",
        std::to_string(kFirstSeed), "--json"};
    if (!opt.scene_dir.empty()) args.insert(args.end(), {"--scene-dir", opt.scene_dir});
    jobs.push_back({file.filename().string(), args, fs::path(file) += ".part", file});
  }
  size_t skipped = 0;
  for (const auto& c : cells) {
    if (finished(c.dir)) {
      ++skipped;
      continue;
    }
    std::vector<std::string> args = {opt.self.string(),
                                     "run",
                                     "--scenario",
                                     c.scenario,
                                     "--uavs",
                                     std::to_string(c.uavs),
                                     "--planner",
                                     c.planner,
                                     "--seed",
                                     std::to_string(kFirstSeed + c.trial),
                                     "--out",
                                     c.dir.string(),
                                     "--coverage-every",
                                     std::to_string(opt.coverage_every)};
    if (c.start_set > 0) args.insert(args.end(), {"--start-set", std::to_string(c.start_set)});
    if (!opt.scene_dir.empty()) args.insert(args.end(), {"--scene-dir", opt.scene_dir});
    fs::create_directories(c.dir);
    jobs.push_back({c.dir.filename().string(), args, c.dir / "mission.log", {}});
  }
  const size_t failed = runJobs(jobs, opt.jobs);
  std::cout << "sweep: " << cells.size() << " runs (" << skipped << " already done, " << failed
            << " jobs failed)" << std::endl;

  // Aggregate.
  std::map<std::string, SweepOracle> oracles;
  for (const auto& s : scenarios) {
    const std::string label = fs::path(s).stem().string();
    oracles[label] = loadOracle(oracleFile(opt.out, label));
  }
  const std::vector<std::string> unsafe = writeSweepTables(opt, cells, oracles);
  writePlots(opt.out, cells);
  std::cout << "sweep: tables in " << (opt.out / "table2.md").string() << ", "
            << (opt.out / "table3.md").string() << ", every run in "
            << (opt.out / "runs.csv").string() << std::endl;
  // Runs in which a UAV flew through the ground truth are results, but never clean ones.
  if (!unsafe.empty()) {
    std::cout << "sweep: UNSAFE, " << unsafe.size() << " of " << cells.size()
              << " runs flew through the ground truth:";
    for (const auto& r : unsafe) std::cout << "\n  " << r;
    std::cout << std::endl;
  }
  if (failed > 0) return 1;
  return unsafe.empty() ? 0 : kExitUnsafe;
}

}  // namespace gs::experiments
