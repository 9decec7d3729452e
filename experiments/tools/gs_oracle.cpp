// gs-oracle: what an omniscient planner would fly. With the ground truth known, choose
// horizontal-camera viewpoints (same camera, clearance and bounds as the mission) that see the
// visible surface by greedy set cover, order them with our TSP solver (iterated local search),
// split the tour over N UAVs to minimise the longest, and report completion time and path length.
// Straight legs between viewpoints (no obstacle detours), so it is close to a lower bound but not a
// strict one; experiments report mission ÷ oracle.
//
// --fly DIR then takes the chosen viewpoints as a mission would: renders each with the
// scenario's camera (stereo noise as configured), integrates the frames into a station map built
// as gsd builds it, writes DIR/mesh.ply and DIR/eval.json and reports the coverage the mission
// evaluation gives them. The set cover counts a sample seen when it is in a frustum and in
// sight; whether the map then holds it within e_max is what the missions are measured by, so
// that coverage is the like-for-like threshold for "time to the oracle's coverage".
//
// A tool, not a library: it links the simulation's scene loading, ray casting and depth camera
// and the station's map config next to the planner's solver. No UAV process ever links it.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <thread>

#include "gs/mapping/mapper.h"
#include "gs/planner/tsp/atsp.h"
#include "gs/protocol/scenario.h"
#include "gs/server/map_config.h"
#include "gs/sim/depth_camera.h"
#include "gs/sim/eval.h"
#include "gs/sim/frames.h"
#include "gs/sim/mesh_io.h"
#include "gs/sim/raycast_scene.h"
#include "gs/sim/scenes.h"

namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;

struct Candidate {
  Vector3d position;
  double yaw = 0.0;
  std::vector<uint32_t> sees;  // sample indices
};

struct Camera {
  double half_h = 0, half_v = 0, min_range = 0, max_range = 0;
};

bool inFrustum(const Camera& cam, const Vector3d& p, double yaw, const Vector3d& x) {
  const Vector3d d = x - p;
  const double fwd = std::cos(yaw) * d.x() + std::sin(yaw) * d.y();
  const double right = std::sin(yaw) * d.x() - std::cos(yaw) * d.y();
  if (fwd < cam.min_range || d.norm() > cam.max_range) return false;
  return std::abs(right) <= std::tan(cam.half_h) * fwd &&
         std::abs(d.z()) <= std::tan(cam.half_v) * fwd;
}

// Splits an ordered tour into `n` consecutive parts so that the slowest UAV (flying from its
// start to its part, then along it) finishes first: binary search on the time bound.
std::vector<std::vector<int>> splitTour(const std::vector<int>& order,
                                        const std::vector<Vector3d>& pts,
                                        const std::vector<Vector3d>& starts, double speed,
                                        double sensing, double* worst) {
  const int n = static_cast<int>(starts.size());
  auto partsFor = [&](double bound, std::vector<std::vector<int>>* parts) {
    parts->assign(n, {});
    size_t i = 0;
    for (int k = 0; k < n && i < order.size(); ++k) {
      Vector3d at = starts[k];
      double t = 0;
      while (i < order.size()) {
        const double step = (pts[order[i]] - at).norm() / speed + sensing;
        if (t + step > bound && !(*parts)[k].empty()) break;
        if (t + step > bound && (*parts)[k].empty()) return false;
        t += step;
        at = pts[order[i]];
        (*parts)[k].push_back(order[i++]);
      }
    }
    return i == order.size();
  };
  double lo = 0, hi = 1.0;
  std::vector<std::vector<int>> parts;
  while (!partsFor(hi, &parts)) hi *= 2;
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (partsFor(mid, &parts)) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  partsFor(hi, &parts);
  *worst = hi;
  return parts;
}

struct Flight {
  std::size_t frames = 0;
  gs::sim::EvalResult eval;
  double wall_s = 0.0;
};

// Renders and integrates the viewpoints in order, meshes the map and evaluates the mesh as
// `mission run` does (same map, camera and evaluation configs from the scenario).
gs::protocol::Result<Flight> fly(const gs::protocol::Scenario& s, const gs::sim::TriangleMesh& gt,
                                 const gs::sim::RaycastScene& scene,
                                 const std::vector<gs::sim::UavPose>& poses, uint64_t seed,
                                 const std::filesystem::path& dir) {
  using gs::protocol::Error;
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);  // before the work: a bad path fails at once
  if (ec) return Error{"fly", dir.string() + ": " + ec.message()};
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  gs::mapping::Mapper::Config mc = gs::server::mapperConfig(s, static_cast<int>(cores));
  mc.update_ises = false;  // only the mesh is wanted
  mc.update_collision = false;
  gs::mapping::Mapper mapper(mc);
  const gs::sim::DepthCamera camera(gs::sim::depthCameraConfig(s));
  const auto& cc = camera.config();
  Flight out;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Eigen::Isometry3d T_W_C = gs::sim::T_W_C(poses[k]);
    const gs::sim::DepthImage image = camera.render(scene, T_W_C, seed * 1000003ull + k);
    // Through the wire encoding, as a UAV's frame reaches gsd.
    const std::vector<uint16_t> depth_mm = gs::sim::toMillimetres(image);
    gs::mapping::DepthFrame frame;
    frame.width = image.width;
    frame.height = image.height;
    frame.depth_mm = depth_mm;
    frame.intrinsics = {cc.fx, cc.fy, cc.cx, cc.cy, cc.min_range, cc.max_range};
    frame.T_W_C = T_W_C;
    const auto r = mapper.integrate(frame);
    if (!r.ok()) return Error{"fly", "viewpoint " + std::to_string(k) + ": " + r.status.message};
    ++out.frames;
  }
  const std::string mesh_file = (dir / "mesh.ply").string();
  if (const auto st = gs::mapping::writePly(mapper.mesh().extract(), mesh_file); !st.ok())
    return Error{"fly", mesh_file + ": " + st.message};
  auto rec = gs::sim::loadMesh(mesh_file);
  if (!rec) return Error{"fly", rec.error().message()};
  gs::sim::EvalConfig ec_cfg = gs::sim::evalConfigFor(s);
  ec_cfg.seed = seed;
  auto eval = gs::sim::evaluate(gt, *rec, ec_cfg);
  if (!eval) return Error{"fly", eval.error().message()};
  std::ofstream json_out(dir / "eval.json");
  json_out << gs::sim::evalResultJson(*eval) << "\n";
  std::ofstream csv(dir / "viewpoints.csv");
  csv << "x,y,z,yaw\n";
  for (const auto& p : poses)
    csv << p.position.x() << ',' << p.position.y() << ',' << p.position.z() << ',' << p.yaw << '\n';
  if (!json_out || !csv)
    return Error{"fly", "cannot write " + dir.string() + "/eval.json or viewpoints.csv"};
  out.eval = std::move(*eval);
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "gs-oracle: known-map viewpoint set cover + TSP tour (iterated local search) split over N "
      "UAVs"};
  std::string scenario_file, scene_dir, uavs_text = "1,3,5";
  double spacing = 1.0, candidate_spacing = 2.0, target = 0.95;
  bool as_json = false;
  std::string fly_dir;
  uint64_t seed = 1;
  app.add_option("--scenario", scenario_file, "scenario YAML")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--scene-dir", scene_dir, "directory of real scene meshes");
  app.add_option("--uavs", uavs_text, "comma list of fleet sizes")->capture_default_str();
  app.add_option("--spacing", spacing, "surface sample spacing (m)")->capture_default_str();
  app.add_option("--candidate-spacing", candidate_spacing, "viewpoint candidate spacing (m)")
      ->capture_default_str();
  app.add_option("--coverage", target, "share of the coverable samples to cover")
      ->capture_default_str();
  app.add_flag("--json", as_json, "JSON output");
  app.add_option("--fly", fly_dir,
                 "render, map and evaluate the chosen viewpoints as a mission would; outputs in "
                 "this directory");
  app.add_option("--seed", seed, "noise and evaluation seed for --fly")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  auto scenario = gs::protocol::loadScenario(scenario_file);
  if (!scenario) {
    std::cerr << "gs-oracle: " << scenario.error().message() << "\n";
    return 2;
  }
  if (!(spacing > 0.05 && candidate_spacing >= spacing && target > 0 && target <= 1)) {
    std::cerr << "gs-oracle: need 0.05 < spacing <= candidate-spacing and 0 < coverage <= 1\n";
    return 2;
  }
  std::vector<int> fleets;
  {
    std::stringstream ss(uavs_text);
    std::string item;
    while (std::getline(ss, item, ',')) {
      try {
        fleets.push_back(std::stoi(item));
      } catch (const std::exception&) {
        std::cerr << "gs-oracle: --uavs wants integers\n";
        return 2;
      }
      if (fleets.back() < 1 || static_cast<size_t>(fleets.back()) > scenario->uavs.size()) {
        std::cerr << "gs-oracle: the scenario has " << scenario->uavs.size() << " UAV starts\n";
        return 2;
      }
    }
  }
  auto mesh = gs::sim::loadScene(*scenario, scene_dir);
  if (!mesh) {
    std::cerr << "gs-oracle: " << mesh.error().message() << "\n";
    return 2;
  }
  auto scene = gs::sim::RaycastScene::build(*mesh);
  if (!scene) {
    std::cerr << "gs-oracle: " << scene.error().message() << "\n";
    return 1;
  }
  const auto& s = *scenario;
  Camera cam;
  cam.half_h = std::atan(0.5 * s.camera.width / s.camera.fx);
  cam.half_v = std::atan(0.5 * s.camera.height / s.camera.fy);
  cam.min_range = s.camera.min_range;
  cam.max_range = s.camera.max_range;
  const double r = s.uav.collision_radius;
  const double min_z = s.bounds.min.z() + s.uav.min_altitude;
  const double max_elev = 0.9 * cam.half_v;

  const auto samples = gs::sim::sampleSurface(*mesh, spacing, 1);
  const auto cand_samples = gs::sim::sampleSurface(*mesh, candidate_spacing, 2);
  std::vector<Candidate> candidates;
  auto tryCandidate = [&](const Vector3d& x, const Vector3d& dir) {
    const Vector3d p = x + s.planner.delta_pose * dir;
    if ((p.array() < s.bounds.min.array()).any() || (p.array() > s.bounds.max.array()).any() ||
        p.z() < min_z) {
      return;
    }
    if (scene->closestPoint(p.cast<float>(), static_cast<float>(r)).found()) return;
    candidates.push_back({p, std::atan2(x.y() - p.y(), x.x() - p.x()), {}});
  };
  for (const auto& cs : cand_samples) {
    const Vector3d x = cs.position.cast<double>();
    for (const double side : {1.0, -1.0}) {  // faces are two-sided: try both
      const Vector3d n = side * cs.normal.cast<double>().normalized();
      const Vector3d h(n.x(), n.y(), 0.0);
      const double elev = std::clamp(std::asin(std::clamp(n.z(), -1.0, 1.0)), -max_elev, max_elev);
      if (h.norm() > 0.2) {
        const Vector3d hd = h.normalized();
        tryCandidate(x, std::cos(elev) * hd + std::sin(elev) * Vector3d::UnitZ());
      } else {  // floors and roofs: look at them from four sides at the steepest angle
        for (int a = 0; a < 4; ++a) {
          const double az = a * std::numbers::pi / 2;
          const Vector3d hd(std::cos(az), std::sin(az), 0.0);
          tryCandidate(x, std::cos(elev) * hd + std::sin(elev) * Vector3d::UnitZ());
        }
      }
    }
  }
  // Visibility: frustum, range, and a clear line of sight.
  std::vector<char> coverable(samples.size(), 0);
  auto see = [&](size_t c) {
    auto& cand = candidates[c];
    for (uint32_t i = 0; i < samples.size(); ++i) {
      const Vector3d x = samples[i].position.cast<double>();
      if ((x - cand.position).squaredNorm() > cam.max_range * cam.max_range) continue;
      if (!inFrustum(cam, cand.position, cand.yaw, x)) continue;
      gs::sim::Ray ray;
      ray.origin = cand.position.cast<float>();
      ray.direction = (x - cand.position).cast<float>();
      ray.t_far = 1.0f - static_cast<float>(0.05 / (x - cand.position).norm());
      if (!scene->occluded(ray)) cand.sees.push_back(i);
    }
  };
  {
    // Candidates are independent: split them over the cores (each writes its own list).
    const unsigned workers = std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::thread> pool;
    for (unsigned w = 0; w < workers; ++w) {
      pool.emplace_back([&, w] {
        for (size_t c = w; c < candidates.size(); c += workers) see(c);
      });
    }
    for (auto& t : pool) t.join();
  }
  for (const auto& c : candidates) {
    for (uint32_t i : c.sees) coverable[i] = 1;
  }
  const size_t n_coverable = std::count(coverable.begin(), coverable.end(), 1);
  // Greedy set cover.
  std::vector<char> covered(samples.size(), 0);
  std::vector<char> used(candidates.size(), 0);
  std::vector<int> chosen;
  size_t n_covered = 0;
  while (n_covered < target * n_coverable) {
    int best = -1;
    size_t best_gain = 0;
    for (size_t c = 0; c < candidates.size(); ++c) {
      if (used[c]) continue;
      size_t gain = 0;
      for (uint32_t i : candidates[c].sees) gain += covered[i] ? 0 : 1;
      if (gain > best_gain) {
        best_gain = gain;
        best = static_cast<int>(c);
      }
    }
    if (best < 0) break;
    used[best] = 1;
    chosen.push_back(best);
    for (uint32_t i : candidates[best].sees) {
      n_covered += covered[i] ? 0 : 1;
      covered[i] = 1;
    }
  }

  // One open tour from the fleet's mean start, then a min–max split per fleet size.
  std::vector<Vector3d> pts;
  for (int c : chosen) pts.push_back(candidates[c].position);
  nlohmann::json result = {
      {"scenario", s.name},
      {"samples", samples.size()},
      {"coverable_samples", n_coverable},
      {"candidates", candidates.size()},
      {"viewpoints", chosen.size()},
      {"coverage_of_coverable", n_coverable ? double(n_covered) / n_coverable : 0.0},
      {"fleets", nlohmann::json::array()}};
  for (int n : fleets) {
    std::vector<Vector3d> starts;
    Vector3d mean = Vector3d::Zero();
    for (int k = 0; k < n; ++k) {
      starts.push_back(s.uavs[k].position);
      mean += s.uavs[k].position;
    }
    mean /= n;
    const int m = static_cast<int>(pts.size());
    gs::planner::tsp::CostMatrix costs(m + 1);
    for (int i = 0; i <= m; ++i) {
      for (int j = 0; j <= m; ++j) {
        const Vector3d a = i == m ? mean : pts[i], b = j == m ? mean : pts[j];
        costs(i, j) = i == j ? 0.0 : (j == m ? 0.0 : (a - b).norm());
      }
    }
    gs::planner::tsp::SolverConfig sc;
    sc.seed = 1;
    sc.max_kicks = 300;
    const auto tour = gs::planner::tsp::solveOpenPath(costs, m, sc);
    std::vector<int> order(tour.order.begin() + 1, tour.order.end());
    double worst = 0;
    const auto parts = splitTour(order, pts, starts, s.uav.speed, s.uav.sensing_time, &worst);
    double total = 0;
    for (int k = 0; k < n; ++k) {
      Vector3d at = starts[k];
      for (int v : parts[k]) {
        total += (pts[v] - at).norm();
        at = pts[v];
      }
    }
    result["fleets"].push_back(
        {{"uavs", n}, {"completion_time_s", worst}, {"path_length_m", total}});
  }
  if (!fly_dir.empty()) {
    std::vector<gs::sim::UavPose> poses;
    for (int c : chosen) poses.push_back({candidates[c].position, candidates[c].yaw});
    const auto flight = fly(s, *mesh, *scene, poses, seed, fly_dir);
    if (!flight) {
      std::cerr << "gs-oracle: --fly: " << flight.error().message() << "\n";
      return 1;
    }
    result["flown"] = {{"frames", flight->frames},
                       {"coverage_pct", flight->eval.coverage_pct},
                       {"error_mean_cm", flight->eval.error_mean_cm},
                       {"error_std_cm", flight->eval.error_std_cm},
                       {"rmse_cm", flight->eval.rmse_cm},
                       {"seed", seed},
                       {"wall_time_s", flight->wall_s}};
  }
  if (as_json) {
    std::cout << result.dump(2) << "\n";
  } else {
    std::cout << "gs-oracle: " << s.name << ": " << chosen.size() << " viewpoints cover "
              << 100.0 * result["coverage_of_coverable"].get<double>() << " % of " << n_coverable
              << " coverable samples (" << samples.size() << " sampled)\n";
    for (const auto& f : result["fleets"]) {
      std::cout << "  " << f["uavs"] << " UAVs: completion " << f["completion_time_s"].get<double>()
                << " s, path " << f["path_length_m"].get<double>() << " m\n";
    }
    if (result.contains("flown")) {
      const auto& f = result["flown"];
      std::cout << "  flown: " << f["frames"] << " frames, evaluated coverage "
                << f["coverage_pct"].get<double>() << " %, RMSE " << f["rmse_cm"].get<double>()
                << " cm (" << fly_dir << ")\n";
    }
  }
  return 0;
}
