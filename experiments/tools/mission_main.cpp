// mission: runs a whole simulated mission as real processes — one gsd and N uav-sim on a DDS
// domain and partition unique to the run — shows its progress, evaluates the reconstruction
// against the scenario's ground truth and writes metrics.json (DESIGN.md keys).
// Project headers first: they pull in Eigen, which must not see the POSIX and httplib macros.
#include "gs/protocol/fleet_keys.h"
#include "gs/protocol/scenario.h"
#include "gs/sim/eval.h"
#include "gs/sim/mesh_io.h"
#include "gs/sim/path_clearance.h"
#include "gs/sim/scenes.h"
#include "gs/sim/start_sampler.h"
#include "mission_safety.h"
#include "mission_sweep.h"

#include <fcntl.h>
#include <httplib.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <regex>
#include <sstream>
#include <thread>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

struct Child {
  std::string name;
  pid_t pid = -1;
  bool running = false;
  int status = 0;
  fs::path log;
};

// The line of a child's log that says why it failed: the last error line, else the last line.
std::string failureLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last, last_error;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.find("error") != std::string::npos || line.find("critical") != std::string::npos) {
      last_error = line;
    }
  }
  return last_error.empty() ? last : last_error;
}

// Starts `args` with stdout and stderr appended to `log`.
bool spawnChild(Child& child, const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const int rc = posix_spawn(&child.pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  child.running = rc == 0;
  child.log = log;
  if (rc != 0) std::cerr << "mission: cannot start " << args[0] << ": " << strerror(rc) << "\n";
  return rc == 0;
}

bool poll(Child& c) {
  if (!c.running) return false;
  int status = 0;
  if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
    c.running = false;
    c.status = status;
    return false;
  }
  return true;
}

std::string describeExit(const Child& c) {
  if (WIFEXITED(c.status)) return "exit code " + std::to_string(WEXITSTATUS(c.status));
  if (WIFSIGNALED(c.status)) return "killed by signal " + std::to_string(WTERMSIG(c.status));
  return "ended";
}

void stopAll(std::vector<Child>& children, std::chrono::seconds grace) {
  for (auto& c : children) {
    if (poll(c)) kill(c.pid, SIGTERM);
  }
  const auto deadline = Clock::now() + grace;
  for (;;) {
    bool any = false;
    for (auto& c : children) any = poll(c) || any;
    if (!any) return;
    if (Clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (auto& c : children) {
    if (poll(c)) {
      kill(c.pid, SIGKILL);
      waitpid(c.pid, &c.status, 0);
      c.running = false;
    }
  }
}

std::string randomHex(int n) {
  std::random_device rd;
  std::string s;
  for (int i = 0; i < n; ++i) s += "0123456789abcdef"[rd() % 16];
  return s;
}

// The REST token for gsd in a file only its owner can read (created 0600, whatever the
// umask), so that it is not on gsd's command line for every `ps` to show.
bool writeTokenFile(const fs::path& path, const std::string& token) {
  std::error_code ec;
  fs::remove(path, ec);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) return false;
  const std::string line = token + "\n";
  const bool ok = ::fchmod(fd, 0600) == 0 &&
                  ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  ::close(fd);
  return ok;
}

// gsd prints "gsd: listening on http://HOST:PORT/" once it serves.
int waitForPort(const fs::path& log, const Child& gsd, std::chrono::seconds timeout) {
  const std::regex re("listening on http://[^:]+:([0-9]+)/");
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline && gsd.running) {
    std::ifstream in(log);
    std::string line;
    std::smatch m;
    while (std::getline(in, line)) {
      if (std::regex_search(line, m, re)) return std::stoi(m[1]);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return -1;
}

fs::path selfDir() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : p.parent_path();
}

std::string fmt(double v, int prec = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

// Coverage against sim time from gsd's mesh snapshots (OUT/meshes/mesh_tNNNNNN.ply), plus
// the final mesh at the completion time: OUT/coverage.csv, and the snapshots are removed.
void writeCoverageSeries(const gs::sim::EvalReference& ref, const fs::path& out,
                         const json& metrics, const gs::sim::EvalResult* final_result) {
  std::vector<std::pair<long, fs::path>> snapshots;
  std::error_code ec;
  const std::regex name(R"(mesh_t(\d+)\.ply)");
  for (const auto& e : fs::directory_iterator(out / "meshes", ec)) {
    std::smatch m;
    const std::string file = e.path().filename().string();
    if (std::regex_match(file, m, name)) snapshots.emplace_back(std::stol(m[1]), e.path());
  }
  std::sort(snapshots.begin(), snapshots.end());
  std::ofstream csv(out / "coverage.csv");
  csv << "t,coverage_pct\n";
  for (const auto& [t, file] : snapshots) {
    auto mesh = gs::sim::loadMesh(file);
    // A snapshot with no faces (nothing meshed yet) does not load: that is 0 % covered.
    auto r = ref.evaluate(mesh ? *mesh : gs::sim::TriangleMesh{});
    if (r) csv << t << ',' << fmt(r->coverage_pct, 3) << '\n';
  }
  if (final_result != nullptr && metrics.value("state", "") == "complete" &&
      metrics.contains("completion_time_s") && metrics["completion_time_s"].is_number()) {
    csv << fmt(metrics["completion_time_s"].get<double>(), 1) << ','
        << fmt(final_result->coverage_pct, 3) << '\n';
  }
  fs::remove_all(out / "meshes", ec);
}

// Start set K: the fleet's starts drawn from K on the ground truth, written into
// OUT/scenario.yaml (a copy of the scenario with those starts and an absolute mesh path) that
// gsd and every uav-sim then read. Returns that file, or "" after printing the error.
std::string writeStartSet(const gs::protocol::Scenario& scenario, const std::string& file,
                          const gs::sim::TriangleMesh& gt, const std::string& scene_dir,
                          uint64_t start_set, int uavs, const fs::path& out,
                          std::vector<gs::protocol::UavStartSpec>& starts) {
  auto sampler = gs::sim::StartSampler::build(gt, gs::sim::startSetConfigFor(scenario));
  auto drawn = sampler
                   ? sampler->draw(start_set, uavs)
                   : gs::protocol::Result<std::vector<gs::protocol::UavStartSpec>>(sampler.error());
  if (!drawn) {
    std::cerr << "mission: " << drawn.error().message() << "\n";
    return "";
  }
  starts = *drawn;
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  auto yaml = gs::sim::scenarioWithStarts(text.str(), scenario, starts, scene_dir);
  if (!yaml) {
    std::cerr << "mission: " << yaml.error().message() << "\n";
    return "";
  }
  const fs::path copy = out / "scenario.yaml";
  std::ofstream(copy) << "# " << scenario.name << " with start set " << start_set
                      << " (written by mission run)\n"
                      << *yaml;
  if (!gs::protocol::loadScenario(copy)) {
    std::cerr << "mission: cannot write " << copy << "\n";
    return "";
  }
  return copy.string();
}

// The evaluation of a mission's outputs in `out` (mesh.ply, paths.csv) against the ground
// truth: coverage and error (also OUT/eval.json), and the flown paths' clearance, into metrics.
void evaluateOutputs(const gs::protocol::Scenario& scenario, const std::string& scene_dir,
                     uint64_t seed, double coverage_every, const fs::path& out,
                     std::optional<gs::sim::TriangleMesh> gt_mesh, json& metrics) {
  auto gt = gt_mesh ? gs::protocol::Result<gs::sim::TriangleMesh>(std::move(*gt_mesh))
                    : gs::sim::loadScene(scenario, scene_dir);
  auto rec = gs::sim::loadMesh(out / "mesh.ply");
  // gsd writes a valid PLY with no faces when nothing was reconstructed; Assimp refuses to
  // read those, and the honest evaluation of nothing is an empty mesh.
  if (!rec && fs::exists(out / "mesh.ply") && metrics.value("frames", 0) == 0) {
    rec = gs::sim::TriangleMesh{};
  }
  if (!gt || !rec) {
    std::cerr << "mission: evaluation skipped: "
              << (!gt ? gt.error().message() : rec.error().message()) << "\n";
    return;
  }
  gs::sim::EvalConfig cfg = gs::sim::evalConfigFor(scenario);
  cfg.seed = seed;
  auto ref = gs::sim::EvalReference::build(*gt, cfg);
  auto r = ref ? ref->evaluate(*rec) : gs::protocol::Result<gs::sim::EvalResult>(ref.error());
  if (ref && coverage_every > 0) writeCoverageSeries(*ref, out, metrics, r ? &*r : nullptr);
  if (!r) {
    std::cerr << "mission: evaluation failed: " << r.error().message() << "\n";
  } else {
    metrics["coverage_pct"] = r->coverage_pct;
    metrics["error_mean_cm"] = r->error_mean_cm;
    metrics["error_std_cm"] = r->error_std_cm;
    metrics["rmse_cm"] = r->rmse_cm;
    metrics["c2m_mean_cm"] = r->c2m_mean_cm;
    metrics["spurious_pct"] = r->spurious_pct;
    metrics["eval_wall_time_s"] = r->wall_time_s;
    std::ofstream(out / "eval.json") << gs::sim::evalResultJson(*r) << "\n";
  }
  if (ref) {
    gs::sim::writeClearance(ref->groundTruth(), out, scenario.uav.collision_radius, metrics);
  }
}

void printSummary(const json& metrics, const gs::protocol::Scenario& scenario, int uavs,
                  const std::string& planner, const fs::path& out) {
  auto num = [&](const char* key, int prec = 1) {
    return metrics.contains(key) && metrics[key].is_number() ? fmt(metrics[key].get<double>(), prec)
                                                             : std::string("-");
  };
  const std::string unsafe = gs::sim::unsafeLine(metrics);
  const std::string reason = metrics.value("end_reason", "");
  std::cout << "mission " << metrics.value("state", "?") << (unsafe.empty() ? "" : " (UNSAFE)")
            << (metrics.value("state", "") == "complete" || reason.empty() ? ""
                                                                           : " (" + reason + ")")
            << ": " << scenario.name << ", " << uavs << " UAVs, " << planner << "\n"
            << gs::sim::startLine(metrics) << "  completion time      " << num("completion_time_s")
            << " s (sim)\n"
            << "  path length          " << num("path_length_m") << " m total\n"
            << "  coverage             " << num("coverage_pct", 2) << " %\n"
            << "  error mean / std     " << num("error_mean_cm", 2) << " / "
            << num("error_std_cm", 2) << " cm\n"
            << "  RMSE                 " << num("rmse_cm", 2) << " cm\n"
            << "  closest approach     " << num("min_clearance_m", 2) << " m ("
            << metrics.value("surface_crossings", 0) << " surface crossings)\n"
            << gs::sim::separationLine(metrics, scenario.uav.collision_radius)
            << "  frames, replans      " << metrics.value("frames", 0) << ", "
            << metrics.value("replans", 0) << "\n"
            << "  ISEs left / given up " << metrics.value("ises_remaining", 0) << " / "
            << metrics.value("ises_unreachable", 0) << "\n"
            << "  wall time            " << num("mission_wall_time_s") << " s\n"
            << "  mesh                 " << (out / "mesh.ply").string() << "\n"
            << "  metrics              " << (out / "metrics.json").string() << std::endl;
  if (!unsafe.empty()) std::cout << "mission " << unsafe << std::flush;
}

// `mission eval`: the evaluation `mission run` does after its processes end, on the outputs of
// a gsd started by other means (scripts/chaos.sh, the network-namespace test). gsd's
// metrics.json in OUT gets the evaluation's keys; the exit code is `mission run`'s.
int evalOutputs(const std::string& scenario_file, const fs::path& out, const std::string& scene_dir,
                uint64_t seed) {
  auto scenario = gs::protocol::loadScenario(scenario_file);
  if (!scenario) {
    std::cerr << "mission: " << scenario.error().message() << "\n";
    return 2;
  }
  json metrics;
  {
    std::ifstream in(out / "metrics.json");
    metrics = json::parse(in, nullptr, false);
  }
  if (metrics.is_discarded() || !metrics.is_object()) {
    std::cerr << "mission: no readable metrics.json in " << out << "\n";
    return 1;
  }
  const int uavs = metrics.value("uavs", static_cast<int>(scenario->uavs.size()));
  evaluateOutputs(*scenario, scene_dir, seed, 0.0, out, std::nullopt, metrics);
  gs::sim::writeSeparation(out, metrics);
  if (!metrics.contains("starts")) {
    const size_t n =
        std::min<size_t>(static_cast<size_t>(std::max(uavs, 0)), scenario->uavs.size());
    const std::vector<gs::protocol::UavStartSpec> starts(scenario->uavs.begin(),
                                                         scenario->uavs.begin() + n);
    gs::sim::recordStarts(metrics, 0, starts);
  }
  metrics["scenario"] = scenario->name;
  std::ofstream(out / "metrics.json") << metrics.dump(2) << "\n";
  printSummary(metrics, *scenario, uavs, metrics.value("planner", "?"), out);
  return gs::sim::missionExitCode(0, metrics);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mission: run a simulated multi-UAV reconstruction mission end to end"};
  app.require_subcommand(1);
  auto* run = app.add_subcommand("run", "start gsd and N uav-sim, wait for completion, evaluate");
  std::string scenario_file, planner = "tsga", out_dir, scene_dir, http = "127.0.0.1:0";
  int uavs = 3;
  uint64_t seed = 1, start_set = 0;
  double timeout = 3600.0, linger = 0.0, step = 0.2, coverage_every = 0.0;
  bool no_eval = false, free_running = false, charge = false, no_security = false;
  std::string security_dir;
  run->add_option("--scenario", scenario_file, "scenario YAML")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_option("--uavs", uavs, "fleet size")->capture_default_str();
  run->add_option("--planner", planner, "tsga or nnb")
      ->check(CLI::IsMember({"tsga", "nnb"}))
      ->capture_default_str();
  run->add_option("--seed", seed, "seed of the whole run")->capture_default_str();
  run->add_option("--start-set", start_set,
                  "draw the UAVs' starts from this set (0: the scenario's own starts)")
      ->capture_default_str();
  run->add_option("--out", out_dir, "output directory")->required();
  run->add_option("--scene-dir", scene_dir, "directory of real scene meshes (else GS_SCENE_DIR)");
  run->add_option("--timeout", timeout, "wall-clock limit (s)")->capture_default_str();
  run->add_option("--http", http, "gsd REST address (port 0 = any free port)")
      ->capture_default_str();
  run->add_option("--step", step, "sim seconds per clock tick")->capture_default_str();
  run->add_option("--linger", linger, "keep gsd serving this many seconds after the end");
  run->add_option("--coverage-every", coverage_every,
                  "evaluate the mesh every this many sim seconds too: OUT/coverage.csv (0: off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  run->add_flag("--free-running", free_running, "free-running clock instead of lockstep");
  run->add_flag("--charge-planning-time", charge, "UAVs hover while the station plans");
  run->add_flag("--no-eval", no_eval, "skip the evaluation against the ground truth");
  auto* security_opt =
      run->add_option("--security", security_dir,
                      "fleet keys to use (`gsd keys init`; default: a throw-away fleet in "
                      "OUT/keys, made for this run)")
          ->check(CLI::ExistingDirectory);
  run->add_flag("--no-security", no_security, "plain DDS: no authentication, no encryption")
      ->excludes(security_opt);
  gs::sim::SweepOptions sweep_opt;
  std::string sweep_out;
  auto* sweep = app.add_subcommand(
      "sweep", "run the experiment grid (resumable) and write Table II / III and runs.csv");
  sweep->add_option("--scenarios", sweep_opt.scenarios, "comma list of scenario files")->required();
  sweep->add_option("--uavs", sweep_opt.uavs, "comma list of fleet sizes")->capture_default_str();
  sweep->add_option("--planners", sweep_opt.planners, "comma list of tsga, nnb")
      ->capture_default_str();
  sweep->add_option("--trials", sweep_opt.trials, "runs per cell (seeds 1000, 1001, ...)")
      ->capture_default_str();
  sweep
      ->add_option("--start-sets", sweep_opt.start_sets,
                   "randomized start sets per trial, run besides the scenario's own starts")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  sweep->add_option("--jobs", sweep_opt.jobs, "runs at once")->capture_default_str();
  sweep->add_option("--out", sweep_out, "output directory")->required();
  sweep->add_option("--scene-dir", sweep_opt.scene_dir, "directory of real scene meshes");
  sweep
      ->add_option("--coverage-every", sweep_opt.coverage_every,
                   "sim seconds between coverage evaluations of each run")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  bool no_oracle = false;
  sweep->add_flag("--no-oracle", no_oracle, "skip gs-oracle (no \"÷ oracle\" columns)");
  auto* eval = app.add_subcommand(
      "eval",
      "evaluate the outputs of a gsd run in --out (as `mission run` does at its end) and add the "
      "results to its metrics.json");
  eval->add_option("--scenario", scenario_file, "scenario YAML the mission flew")
      ->required()
      ->check(CLI::ExistingFile);
  eval->add_option("--out", out_dir, "gsd's --out directory")
      ->required()
      ->check(CLI::ExistingDirectory);
  eval->add_option("--scene-dir", scene_dir, "directory of real scene meshes (else GS_SCENE_DIR)");
  eval->add_option("--seed", seed, "seed of the evaluation's sampling")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (*eval) return evalOutputs(scenario_file, fs::absolute(out_dir), scene_dir, seed);
  if (*sweep) {
    sweep_opt.out = fs::absolute(sweep_out);
    sweep_opt.self = selfDir() / "mission";
    sweep_opt.oracle = !no_oracle;
    std::error_code sec;
    fs::create_directories(sweep_opt.out, sec);
    return gs::sim::runSweep(sweep_opt);
  }

  auto scenario = gs::protocol::loadScenario(scenario_file);
  if (!scenario) {
    std::cerr << "mission: " << scenario.error().message() << "\n";
    return 2;
  }
  if (uavs < 1 || uavs > 64) {
    std::cerr << "mission: --uavs must be in [1, 64]\n";
    return 2;
  }
  if (start_set == 0 && static_cast<size_t>(uavs) > scenario->uavs.size()) {
    std::cerr << "mission: the scenario has " << scenario->uavs.size() << " UAV starts, " << uavs
              << " requested (or draw them: --start-set K)\n";
    return 2;
  }
  const fs::path out = fs::absolute(out_dir);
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
  const uint32_t domain = 1 + (static_cast<uint32_t>(getpid()) ^ rd()) % 230;
  const std::string partition = "mission-" + std::to_string(getpid()) + "-" + randomHex(6);
  const std::string token = randomHex(24);
  std::string scen_abs = fs::absolute(scenario_file).string();
  // The ground truth, loaded before the mission only when the starts are drawn on it.
  std::optional<gs::sim::TriangleMesh> gt_mesh;
  std::vector<gs::protocol::UavStartSpec> starts(
      scenario->uavs.begin(),
      scenario->uavs.begin() + std::min<size_t>(uavs, scenario->uavs.size()));
  if (start_set > 0) {
    auto gt = gs::sim::loadScene(*scenario, scene_dir);
    if (!gt) {
      std::cerr << "mission: --start-set needs the ground truth: " << gt.error().message() << "\n";
      return 2;
    }
    gt_mesh = std::move(gt).value();
    scen_abs =
        writeStartSet(*scenario, scenario_file, *gt_mesh, scene_dir, start_set, uavs, out, starts);
    if (scen_abs.empty()) return 2;
    std::cout << "mission: start set " << start_set << " in " << scen_abs << std::endl;
  } else {
    fs::remove(out / "scenario.yaml", ec);  // a start set's copy from an earlier run here
  }

  // Secure by default: a fleet of its own for this run, allowed on this run's partition only.
  if (!no_security && security_dir.empty()) {
    const fs::path keys = out / "keys";
    fs::remove_all(keys, ec);
    gs::protocol::FleetKeysOptions ko;
    ko.uavs = static_cast<uint32_t>(uavs);
    ko.partition = partition;
    ko.domain_min = ko.domain_max = domain;
    ko.validity_days = 2;
    if (auto e = gs::protocol::makeFleetKeys(keys, ko)) {
      std::cerr << "mission: fleet keys: " << e->message() << "\n";
      return 2;
    }
    security_dir = keys.string();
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
                                       std::to_string(uavs),
                                       "--planner",
                                       planner,
                                       "--seed",
                                       std::to_string(seed),
                                       "--domain",
                                       std::to_string(domain),
                                       "--partition",
                                       partition,
                                       "--out",
                                       out.string(),
                                       "--http",
                                       http,
                                       "--token-from",
                                       token_file.string(),
                                       "--step",
                                       fmt(step, 4)};
  if (!security_dir.empty()) gsd_args.insert(gsd_args.end(), {"--security", security_dir});
  if (free_running) gsd_args.push_back("--free-running");
  if (charge) gsd_args.push_back("--charge-planning-time");
  if (linger > 0) gsd_args.insert(gsd_args.end(), {"--linger", fmt(linger, 1)});
  if (coverage_every > 0) gsd_args.insert(gsd_args.end(), {"--mesh-every", fmt(coverage_every, 1)});
  if (!spawnChild(children[0], gsd_args, logs / "gsd.log")) return 1;
  const int port = waitForPort(logs / "gsd.log", children[0], std::chrono::seconds(20));
  if (port <= 0) {
    poll(children[0]);
    std::cerr << "mission: gsd did not start (see " << (logs / "gsd.log") << ")\n";
    stopAll(children, std::chrono::seconds(2));
    return 1;
  }
  const std::string host = http.substr(0, http.rfind(':'));
  std::cout << "mission: dashboard http://" << host << ":" << port << "/  (token " << token
            << ")\nmission: logs in " << logs.string() << std::endl;
  for (int i = 0; i < uavs; ++i) {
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
                                  std::to_string(seed)};
    if (!scene_dir.empty()) a.insert(a.end(), {"--scene-dir", fs::absolute(scene_dir).string()});
    if (!security_dir.empty()) a.insert(a.end(), {"--security", security_dir});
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
      if (WIFEXITED(st) && WEXITSTATUS(st) == 0) continue;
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
    if (std::chrono::duration<double>(Clock::now() - t0).count() > timeout) {
      std::cerr << (tty ? "\n" : "") << "mission: wall-clock timeout after " << timeout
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
              std::to_string(s.value("uavs_active", 0)) + "/" + std::to_string(uavs) + " replans " +
              std::to_string(s.value("replans", 0));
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
  if (!no_eval) {
    evaluateOutputs(*scenario, scene_dir, seed, coverage_every, out, std::move(gt_mesh), metrics);
  }
  gs::sim::writeSeparation(out, metrics);
  gs::sim::recordStarts(metrics, start_set, starts);
  metrics["scenario"] = scenario->name;
  metrics["mission_wall_time_s"] = std::chrono::duration<double>(Clock::now() - t0).count();
  std::ofstream(out / "metrics.json") << metrics.dump(2) << "\n";
  printSummary(metrics, *scenario, uavs, planner, out);
  return gs::sim::missionExitCode(rc, metrics);
}
