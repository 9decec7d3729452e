// `mission sweep`: the experiment grid (scenarios × fleet sizes × planners × trials) as
// `mission run` child processes, at most J at once, resumable, then aggregated into the
// paper's Table II / III layout (mean ± std) and a CSV of every run.
#include "mission_sweep.h"

#include "gs/sim/coverage_curve.h"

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

namespace gs::sim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Trial t runs with seed kFirstSeed + t; the oracle is flown with the first trial's seed.
constexpr int kFirstSeed = 1000;

struct Cell {
  std::string scenario;  // path as given
  std::string label;     // file stem
  int uavs = 1;
  std::string planner;
  int trial = 0;
  fs::path dir;
};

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
  // A run stopped by a person (Ctrl-C of the sweep, a stop over REST) says nothing about the
  // planner: it is redone. Any other end, a time limit or lost UAVs included, is a result.
  if (m.value("state", "") == "aborted") {
    const std::string reason = m.value("end_reason", "");
    if (reason == "signal" || reason == "stopped over REST" || reason == "stopped") return false;
  }
  return true;
}

struct Stat {
  double mean = 0, std = 0;
  int n = 0;
};

Stat stat(const std::vector<double>& v) {
  Stat s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = s.n > 1 ? std::sqrt(s.std / (s.n - 1)) : 0.0;
  return s;
}

std::string pm(const Stat& s, int prec = 1) {
  if (s.n == 0) return "—";
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(prec);
  o << s.mean << " ± " << s.std;
  return o.str();
}

std::string minutes(const Stat& s) {
  if (s.n == 0) return "—";
  const int total = static_cast<int>(std::lround(s.mean));
  std::ostringstream o;
  o << total / 60 << "'" << (total % 60 < 10 ? "0" : "") << total % 60 << "'' ± "
    << std::lround(s.std) << " s";
  return o.str();
}

// PNG plots with gnuplot (Debian gnuplot-nox), when it is installed: ISEs left against sim
// time for every fleet size and planner (first trial), and top views of the flown paths.
void writePlots(const fs::path& out, const std::vector<Cell>& cells) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    std::cout << "sweep: gnuplot not found, no plots (apt-get install gnuplot-nox)" << std::endl;
    return;
  }
  std::map<std::string, std::vector<const Cell*>> by_scenario;
  for (const auto& c : cells) {
    if (c.trial == 0 && fs::exists(c.dir / "timeline.csv")) by_scenario[c.label].push_back(&c);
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
    for (const Cell* c : runs) {
      if (!fs::exists(c->dir / "coverage.csv")) continue;
      gp << (first ? "" : ", ") << "'" << (c->dir / "coverage.csv").string()
         << "' using 1:2 with linespoints lw 2 title '" << c->uavs << " UAV " << c->planner << "'";
      first = false;
    }
    if (first) gp << "NaN notitle";
    gp << "\nset autoscale y\n";
    for (const Cell* c : runs) {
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
// (the mission ended without completing) is a result, not a failure.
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
      const bool ok = WIFEXITED(st) && (WEXITSTATUS(st) == 0 || WEXITSTATUS(st) == 3);
      if (ok && !it->second->keep_as.empty()) {
        std::error_code ec;
        fs::rename(it->second->log, it->second->keep_as, ec);
      }
      std::cout << "sweep: " << it->second->name << (ok ? " done" : " FAILED") << std::endl;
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

// A scenario's oracle, if its JSON is there: completion time and path length per fleet size,
// the share of the coverable surface its viewpoints cover by its own count (95 % without a
// JSON), and the coverage the mission evaluation gives its viewpoints flown (gs-oracle --fly;
// NaN if not flown).
struct Oracle {
  std::map<int, std::pair<double, double>> fleets;
  double coverage_pct = 95.0;
  double flown_coverage_pct = NAN;
  // The level a mission's coverage curve is compared at: the same evaluation when flown.
  double threshold_pct() const {
    return std::isfinite(flown_coverage_pct) ? flown_coverage_pct : coverage_pct;
  }
};

Oracle loadOracle(const fs::path& file) {
  Oracle out;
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

// When the run's coverage curve first reached level_pct; NaN without a curve or if never.
double timeToCoverageOf(const fs::path& run_dir, double level_pct) {
  std::ifstream in(run_dir / "coverage.csv");
  if (!in) return NAN;
  const auto curve = parseCoverageCurve(in);
  if (!curve.ok()) {
    std::cerr << "sweep: " << (run_dir / "coverage.csv").string() << ": " << curve.error().message()
              << '\n';
    return NAN;
  }
  return timeToCoverage(*curve, level_pct).value_or(NAN);
}

std::string ratio(double a, double b) {
  if (!(b > 0.0) || !std::isfinite(a)) return "—";
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(2);
  o << a / b;
  return o.str();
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
  std::vector<Cell> cells;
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
          cells.push_back({s, label, n, n == 1 ? "tsga" : p, t,
                           opt.out / (label + "-n" + std::to_string(n) + "-" +
                                      (n == 1 ? "tsga" : p) + "-t" + std::to_string(t))});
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
    if (!opt.scene_dir.empty()) args.insert(args.end(), {"--scene-dir", opt.scene_dir});
    fs::create_directories(c.dir);
    jobs.push_back({c.dir.filename().string(), args, c.dir / "mission.log", {}});
  }
  const size_t failed = runJobs(jobs, opt.jobs);
  std::cout << "sweep: " << cells.size() << " runs (" << skipped << " already done, " << failed
            << " jobs failed)" << std::endl;

  // Aggregate.
  std::map<std::string, Oracle> oracles;
  for (const auto& s : scenarios) {
    const std::string label = fs::path(s).stem().string();
    oracles[label] = loadOracle(oracleFile(opt.out, label));
  }
  std::ofstream csv(opt.out / "runs.csv");
  csv << "scenario,uavs,planner,trial,state,completion_time_s,path_length_m,coverage_pct,"
         "error_mean_cm,error_std_cm,rmse_cm,frames,replans,wall_time_s,"
         "time_to_oracle_coverage_s,min_clearance_m,surface_crossings\n";
  using Key = std::tuple<std::string, int, std::string>;
  std::map<Key, std::map<std::string, std::vector<double>>> values;
  const char* keys[] = {"completion_time_s", "path_length_m", "coverage_pct",
                        "error_mean_cm",     "error_std_cm",  "rmse_cm"};
  for (const auto& c : cells) {
    std::ifstream in(c.dir / "metrics.json");
    const json m = in ? json::parse(in, nullptr, false) : json();
    if (m.is_discarded() || !m.is_object()) continue;
    auto num = [&](const char* k) {
      return m.contains(k) && m[k].is_number() ? m[k].get<double>() : NAN;
    };
    csv << c.label << ',' << c.uavs << ',' << c.planner << ',' << c.trial << ','
        << m.value("state", "?");
    for (const char* k : keys) csv << ',' << num(k);
    // The time the run reached the coverage the oracle's viewpoints give (flown and evaluated
    // like the run when the oracle JSON says so): the like-for-like comparison with it (a
    // mission goes on until no ISE is left).
    const double t_oracle_cov = timeToCoverageOf(c.dir, oracles[c.label].threshold_pct());
    csv << ',' << num("frames") << ',' << num("replans") << ',' << num("mission_wall_time_s") << ','
        << t_oracle_cov << ',' << num("min_clearance_m") << ',' << num("surface_crossings") << '\n';
    if (m.value("state", "") != "complete") continue;  // tables average completed runs only
    auto& cell_values = values[{c.label, c.uavs, c.planner}];
    for (const char* k : keys) {
      if (std::isfinite(num(k))) cell_values[k].push_back(num(k));
    }
    // Averaged only when every completed run of the cell reached it (NaN marks one that did
    // not, so the mean is not taken over the fast ones alone).
    cell_values["time_to_oracle_coverage_s"].push_back(t_oracle_cov);
  }

  std::ofstream t2(opt.out / "table2.md");
  t2 << "# Table II (measured): mean ± std over completed runs\n\n"
     << "| scenario | UAVs | planner | runs | path length [m] | completion time | time gain vs 1 "
        "UAV [%] | coverage [%] | error mean [cm] | error std [cm] | RMSE [cm] | time ÷ oracle "
        "| path ÷ oracle | time to the oracle's coverage [s] | that time ÷ oracle |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [key, v] : values) {
    const auto& [label, n, planner] = key;
    const Stat t = stat(v.at("completion_time_s"));
    std::string gain = "—";
    const auto single = values.find({label, 1, "tsga"});
    if (n > 1 && single != values.end()) {
      const double t1 = stat(single->second.at("completion_time_s")).mean;
      std::ostringstream o;
      o.setf(std::ios::fixed);
      o.precision(1);
      o << 100.0 * (t1 - t.mean) / t1;
      gain = o.str();
    }
    auto get = [&](const char* k) { return v.count(k) ? stat(v.at(k)) : Stat{}; };
    t2 << "| " << label << " | " << n << " | " << (n == 1 ? "single" : planner) << " | " << t.n
       << " | " << pm(get("path_length_m")) << " | " << minutes(t) << " | " << gain << " | "
       << pm(get("coverage_pct")) << " | " << pm(get("error_mean_cm"), 2) << " | "
       << pm(get("error_std_cm"), 2) << " | " << pm(get("rmse_cm"), 2) << " | ";
    const std::vector<double>& reach = v.at("time_to_oracle_coverage_s");
    const bool all_reached =
        std::all_of(reach.begin(), reach.end(), [](double x) { return std::isfinite(x); });
    const Stat r = all_reached ? stat(reach) : Stat{};
    const auto& fleets = oracles[label].fleets;
    const auto o = fleets.find(n);
    if (o == fleets.end()) {
      t2 << "— | — | " << (r.n ? pm(r, 0) : "—") << " | — |\n";
    } else {
      t2 << ratio(t.mean, o->second.first) << " | "
         << ratio(get("path_length_m").mean, o->second.second) << " | " << (r.n ? pm(r, 0) : "—")
         << " | " << (r.n ? ratio(r.mean, o->second.first) : "—") << " |\n";
    }
  }
  std::ofstream t3(opt.out / "table3.md");
  t3 << "# Table III (measured): TSGA vs NNB gains, (NNB − TSGA) / NNB\n\n"
     << "| scenario | UAVs | path-length gain [%] | completion-time gain [%] "
        "|\n|---|---|---|---|\n";
  for (const auto& [key, v] : values) {
    const auto& [label, n, planner] = key;
    if (planner != "tsga" || n == 1) continue;
    const auto nnb = values.find({label, n, "nnb"});
    if (nnb == values.end()) continue;
    auto gain = [&](const char* k) {
      const double a = stat(v.at(k)).mean, b = stat(nnb->second.at(k)).mean;
      std::ostringstream o;
      o.setf(std::ios::fixed);
      o.precision(1);
      o << 100.0 * (b - a) / b;
      return o.str();
    };
    t3 << "| " << label << " | " << n << " | " << gain("path_length_m") << " | "
       << gain("completion_time_s") << " |\n";
  }
  t2 << "\nOracle (known map: greedy viewpoint set cover, LK tour split over the fleet; the "
        "share of the coverable surface it covers by its own count";
  bool any_flown = false;
  for (const auto& [label, oracle] : oracles) {
    t2 << (label == oracles.begin()->first ? ": " : ", ") << label << " " << std::fixed
       << std::setprecision(1) << oracle.coverage_pct << " %" << std::defaultfloat;
    any_flown = any_flown || std::isfinite(oracle.flown_coverage_pct);
  }
  if (any_flown) {
    t2 << "; its viewpoints flown, mapped and evaluated as a mission, the level the time to "
          "the oracle's coverage is taken at";
    bool first = true;
    for (const auto& [label, oracle] : oracles) {
      if (!std::isfinite(oracle.flown_coverage_pct)) continue;
      t2 << (first ? ": " : ", ") << label << " " << std::fixed << std::setprecision(1)
         << oracle.flown_coverage_pct << " %" << std::defaultfloat;
      first = false;
    }
  }
  t2 << "):\n\n"
     << "| scenario | UAVs | completion time [s] | path length [m] |\n|---|---|---|---|\n";
  for (const auto& [label, oracle] : oracles) {
    for (const auto& [n, tp] : oracle.fleets) {
      t2 << "| " << label << " | " << n << " | " << std::lround(tp.first) << " | "
         << std::lround(tp.second) << " |\n";
    }
  }
  writePlots(opt.out, cells);
  std::cout << "sweep: tables in " << (opt.out / "table2.md").string() << ", "
            << (opt.out / "table3.md").string() << ", every run in "
            << (opt.out / "runs.csv").string() << std::endl;
  return failed == 0 ? 0 : 1;
}

}  // namespace gs::sim
