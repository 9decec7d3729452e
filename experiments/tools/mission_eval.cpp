#include "mission_eval.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

#include "gs/experiments/mission_safety.h"
#include "gs/experiments/start_sampler.h"
#include "gs/sim/eval.h"
#include "gs/sim/mesh_io.h"
#include "gs/sim/scenes.h"

namespace gs::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

std::string fmt(double v, int prec) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

namespace {

// Coverage against sim time from gsd's mesh snapshots (OUT/meshes/mesh_tNNNNNN.ply), plus
// the final mesh at the completion time: OUT/coverage.csv, and the snapshots are removed.
void writeCoverageSeries(const sim::EvalReference& ref, const fs::path& out, const json& metrics,
                         const sim::EvalResult* final_result) {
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
    auto mesh = sim::loadMesh(file);
    // A snapshot with no faces (nothing meshed yet) does not load: that is 0 % covered.
    auto r = ref.evaluate(mesh ? *mesh : sim::TriangleMesh{});
    if (r) csv << t << ',' << fmt(r->coverage_pct, 3) << '\n';
  }
  if (final_result != nullptr && metrics.value("state", "") == "complete" &&
      metrics.contains("completion_time_s") && metrics["completion_time_s"].is_number()) {
    csv << fmt(metrics["completion_time_s"].get<double>(), 1) << ','
        << fmt(final_result->coverage_pct, 3) << '\n';
  }
  fs::remove_all(out / "meshes", ec);
}

}  // namespace

std::string writeStartSet(const protocol::Scenario& scenario, const std::string& file,
                          const sim::TriangleMesh& gt, const std::string& scene_dir,
                          uint64_t start_set, int uavs, const fs::path& out,
                          std::vector<protocol::UavStartSpec>& starts) {
  auto sampler = StartSampler::build(gt, startSetConfigFor(scenario));
  auto drawn = sampler ? sampler->draw(start_set, uavs)
                       : protocol::Result<std::vector<protocol::UavStartSpec>>(sampler.error());
  if (!drawn) {
    std::cerr << "mission: " << drawn.error().message() << "\n";
    return "";
  }
  starts = *drawn;
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  auto yaml = scenarioWithStarts(text.str(), scenario, starts, scene_dir);
  if (!yaml) {
    std::cerr << "mission: " << yaml.error().message() << "\n";
    return "";
  }
  const fs::path copy = out / "scenario.yaml";
  std::ofstream(copy) << "# " << scenario.name << " with start set " << start_set
                      << " (written by mission run)\n"
                      << *yaml;
  if (!protocol::loadScenario(copy)) {
    std::cerr << "mission: cannot write " << copy << "\n";
    return "";
  }
  return copy.string();
}

void evaluateOutputs(const protocol::Scenario& scenario, const std::string& scene_dir,
                     uint64_t seed, double coverage_every, const fs::path& out,
                     std::optional<sim::TriangleMesh> gt_mesh, json& metrics) {
  auto gt = gt_mesh ? protocol::Result<sim::TriangleMesh>(std::move(*gt_mesh))
                    : sim::loadScene(scenario, scene_dir);
  auto rec = sim::loadMesh(out / "mesh.ply");
  // gsd writes a valid PLY with no faces when nothing was reconstructed; Assimp refuses to
  // read those, and the honest evaluation of nothing is an empty mesh.
  if (!rec && fs::exists(out / "mesh.ply") && metrics.value("frames", 0) == 0) {
    rec = sim::TriangleMesh{};
  }
  if (!gt || !rec) {
    std::cerr << "mission: evaluation skipped: "
              << (!gt ? gt.error().message() : rec.error().message()) << "\n";
    return;
  }
  sim::EvalConfig cfg = sim::evalConfigFor(scenario);
  cfg.seed = seed;
  auto ref = sim::EvalReference::build(*gt, cfg);
  auto r = ref ? ref->evaluate(*rec) : protocol::Result<sim::EvalResult>(ref.error());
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
    std::ofstream(out / "eval.json") << sim::evalResultJson(*r) << "\n";
  }
  if (ref) {
    writeClearance(ref->groundTruth(), out, scenario.uav.collision_radius, metrics);
  }
}

void printSummary(const json& metrics, const protocol::Scenario& scenario, int uavs,
                  const std::string& planner, const fs::path& out) {
  auto num = [&](const char* key, int prec = 1) {
    return metrics.contains(key) && metrics[key].is_number() ? fmt(metrics[key].get<double>(), prec)
                                                             : std::string("-");
  };
  const std::string unsafe = unsafeLine(metrics);
  const std::string reason = metrics.value("end_reason", "");
  std::cout << "mission " << metrics.value("state", "?") << (unsafe.empty() ? "" : " (UNSAFE)")
            << (metrics.value("state", "") == "complete" || reason.empty() ? ""
                                                                           : " (" + reason + ")")
            << ": " << scenario.name << ", " << uavs << " UAVs, " << planner << "\n"
            << startLine(metrics) << "  completion time      " << num("completion_time_s")
            << " s (sim)\n"
            << "  path length          " << num("path_length_m") << " m total\n"
            << "  coverage             " << num("coverage_pct", 2) << " %\n"
            << "  error mean / std     " << num("error_mean_cm", 2) << " / "
            << num("error_std_cm", 2) << " cm\n"
            << "  RMSE                 " << num("rmse_cm", 2) << " cm\n"
            << "  closest approach     " << num("min_clearance_m", 2) << " m ("
            << metrics.value("surface_crossings", 0) << " surface crossings)\n"
            << separationLine(metrics, scenario.uav.collision_radius) << "  frames, replans      "
            << metrics.value("frames", 0) << ", " << metrics.value("replans", 0) << "\n"
            << "  ISEs left / given up " << metrics.value("ises_remaining", 0) << " / "
            << metrics.value("ises_unreachable", 0) << "\n"
            << "  wall time            " << num("mission_wall_time_s") << " s\n"
            << "  mesh                 " << (out / "mesh.ply").string() << "\n"
            << "  metrics              " << (out / "metrics.json").string() << std::endl;
  if (!unsafe.empty()) std::cout << "mission " << unsafe << std::flush;
}

int evalOutputs(const std::string& scenario_file, const fs::path& out, const std::string& scene_dir,
                uint64_t seed) {
  auto scenario = protocol::loadScenario(scenario_file);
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
  writeSeparation(out, metrics);
  if (!metrics.contains("starts")) {
    const size_t n =
        std::min<size_t>(static_cast<size_t>(std::max(uavs, 0)), scenario->uavs.size());
    const std::vector<protocol::UavStartSpec> starts(scenario->uavs.begin(),
                                                     scenario->uavs.begin() + n);
    recordStarts(metrics, 0, starts);
  }
  metrics["scenario"] = scenario->name;
  std::ofstream(out / "metrics.json") << metrics.dump(2) << "\n";
  printSummary(metrics, *scenario, uavs, metrics.value("planner", "?"), out);
  return missionExitCode(0, metrics);
}

}  // namespace gs::experiments
