// mission: runs a whole simulated mission as real processes — one gsd and N uav-sim on a DDS
// domain and partition unique to the run — shows its progress, evaluates the reconstruction
// against the scenario's ground truth and writes metrics.json (DESIGN.md keys); `mission sweep`
// runs the experiment grid of such missions, `mission eval` the evaluation alone.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>

#include "mission_eval.h"
#include "mission_processes.h"
#include "mission_run.h"
#include "mission_sweep.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  CLI::App app{"mission: run a simulated multi-UAV reconstruction mission end to end"};
  app.require_subcommand(1);
  auto* run = app.add_subcommand("run", "start gsd and N uav-sim, wait for completion, evaluate");
  gs::experiments::RunOptions opt;
  run->add_option("--scenario", opt.scenario_file, "scenario YAML")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_option("--uavs", opt.uavs, "fleet size")->capture_default_str();
  run->add_option("--planner", opt.planner, "tsga or nnb")
      ->check(CLI::IsMember({"tsga", "nnb"}))
      ->capture_default_str();
  run->add_option("--seed", opt.seed, "seed of the whole run")->capture_default_str();
  run->add_option("--start-set", opt.start_set,
                  "draw the UAVs' starts from this set (0: the scenario's own starts)")
      ->capture_default_str();
  run->add_option("--out", opt.out_dir, "output directory")->required();
  run->add_option("--scene-dir", opt.scene_dir,
                  "directory of real scene meshes (else GS_SCENE_DIR)");
  run->add_option("--timeout", opt.timeout, "wall-clock limit (s)")->capture_default_str();
  run->add_option("--domain", opt.domain,
                  "DDS domain of the run (ROS_DOMAIN_ID for ROS 2 tools); default: random, so "
                  "that parallel runs never hear each other")
      ->check(CLI::Range(0, 230));
  run->add_option("--http", opt.http, "gsd REST address (port 0 = any free port)")
      ->capture_default_str();
  run->add_option("--step", opt.step, "sim seconds per clock tick")->capture_default_str();
  run->add_option("--linger", opt.linger, "keep gsd serving this many seconds after the end");
  run->add_option("--coverage-every", opt.coverage_every,
                  "evaluate the mesh every this many sim seconds too: OUT/coverage.csv (0: off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  run->add_flag("--free-running", opt.free_running, "free-running clock instead of lockstep");
  run->add_flag("--keep-journal", opt.keep_journal,
                "keep OUT/journal and OUT/checkpoint (gsd's crash-recovery data) after the end");
  run->add_flag("--ros2", opt.ros2,
                "gsd and every uav-sim on the ROS 2 wire (rt/ topics; implies --free-running)");
  run->add_flag("--charge-planning-time", opt.charge, "UAVs hover while the station plans");
  run->add_flag("--no-eval", opt.no_eval, "skip the evaluation against the ground truth");
  auto* security_opt =
      run->add_option("--security", opt.security_dir,
                      "fleet keys to use (`gsd keys init`; default: a throw-away fleet in "
                      "OUT/keys, made for this run)")
          ->check(CLI::ExistingDirectory);
  run->add_flag("--no-security", opt.no_security, "plain DDS: no authentication, no encryption")
      ->excludes(security_opt);
  gs::experiments::SweepOptions sweep_opt;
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
  eval->add_option("--scenario", opt.scenario_file, "scenario YAML the mission flew")
      ->required()
      ->check(CLI::ExistingFile);
  eval->add_option("--out", opt.out_dir, "gsd's --out directory")
      ->required()
      ->check(CLI::ExistingDirectory);
  eval->add_option("--scene-dir", opt.scene_dir,
                   "directory of real scene meshes (else GS_SCENE_DIR)");
  eval->add_option("--seed", opt.seed, "seed of the evaluation's sampling")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (*eval)
    return gs::experiments::evalOutputs(opt.scenario_file, fs::absolute(opt.out_dir), opt.scene_dir,
                                        opt.seed);
  if (*sweep) {
    sweep_opt.out = fs::absolute(sweep_out);
    sweep_opt.self = gs::experiments::selfDir() / "mission";
    sweep_opt.oracle = !no_oracle;
    std::error_code sec;
    fs::create_directories(sweep_opt.out, sec);
    return gs::experiments::runSweep(sweep_opt);
  }

  return gs::experiments::runMission(opt);
}
