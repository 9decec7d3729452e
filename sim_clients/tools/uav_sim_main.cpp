// uav-sim: the simulated UAV process. Flies a mission with gsd over DDS (the default mode), or
// exports a scene / renders one depth frame for inspection.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "gs/protocol/dds_cli.h"
#include "gs/protocol/fleet_keys.h"
#include "gs/protocol/scenario.h"
#include "gs/sim/depth_camera.h"
#include "gs/sim/frames.h"
#include "gs/sim/mesh_io.h"
#include "gs/sim/scenes.h"
#include "gs/sim/uav_client.h"

namespace {

int exportScene(const std::string& name_or_scenario, const std::string& out,
                const std::string& scene_dir) {
  gs::protocol::Result<gs::sim::TriangleMesh> mesh = gs::protocol::makeError("", "");
  if (name_or_scenario.ends_with(".yaml") || name_or_scenario.ends_with(".yml")) {
    auto s = gs::protocol::loadScenario(name_or_scenario);
    if (!s) {
      std::cerr << "uav-sim: " << s.error().message() << "\n";
      return 2;
    }
    mesh = gs::sim::loadScene(*s, scene_dir);
  } else {
    mesh = gs::sim::builtinScene(name_or_scenario);
  }
  if (!mesh) {
    std::cerr << "uav-sim: " << mesh.error().message() << "\n";
    return 2;
  }
  if (auto err = gs::sim::writePly(*mesh, out)) {
    std::cerr << "uav-sim: " << err->message() << "\n";
    return 1;
  }
  const auto box = mesh->bounds();
  spdlog::info("wrote {} ({} triangles, box [{:.2f} {:.2f} {:.2f}] .. [{:.2f} {:.2f} {:.2f}])", out,
               mesh->numTriangles(), box.min().x(), box.min().y(), box.min().z(), box.max().x(),
               box.max().y(), box.max().z());
  return 0;
}

int renderFrame(const std::string& scenario_file, const std::string& pose_text,
                const std::string& out, const std::string& scene_dir, std::uint64_t seed) {
  auto s = gs::protocol::loadScenario(scenario_file);
  if (!s) {
    std::cerr << "uav-sim: " << s.error().message() << "\n";
    return 2;
  }
  std::vector<double> v;
  std::stringstream ss(pose_text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      v.push_back(std::stod(item));
    } catch (const std::exception&) {
      v.clear();
      break;
    }
  }
  if (v.size() != 4) {
    std::cerr << "uav-sim: --render wants x,y,z,yaw_deg\n";
    return 2;
  }
  auto mesh = gs::sim::loadScene(*s, scene_dir);
  if (!mesh) {
    std::cerr << "uav-sim: " << mesh.error().message() << "\n";
    return 2;
  }
  auto scene = gs::sim::RaycastScene::build(*mesh);
  if (!scene) {
    std::cerr << "uav-sim: " << scene.error().message() << "\n";
    return 1;
  }
  gs::sim::UavPose pose;
  pose.position = Eigen::Vector3d(v[0], v[1], v[2]);
  pose.yaw = v[3] * std::numbers::pi / 180.0;
  const gs::sim::DepthCamera camera(gs::sim::depthCameraConfig(*s));
  const auto image = camera.render(*scene, gs::sim::T_W_C(pose), seed);
  std::vector<std::uint16_t> mm = gs::sim::toMillimetres(image);
  const cv::Mat png(image.height, image.width, CV_16U, mm.data());
  bool ok = false;
  try {
    ok = cv::imwrite(out, png);
  } catch (const cv::Exception& e) {
    std::cerr << "uav-sim: " << e.what() << "\n";
  }
  if (!ok) {
    std::cerr << "uav-sim: cannot write " << out << " (use a .png name)\n";
    return 1;
  }
  std::size_t valid = 0;
  for (auto d : mm) valid += d > 0;
  spdlog::info("wrote {} ({}x{} uint16 mm, {:.1f} % valid)", out, image.width, image.height,
               100.0 * valid / mm.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "uav-sim: simulated UAV (ray-cast stereo depth camera on the ground-truth scene, 4-DoF "
      "kinematics on a sim clock).\nModes:\n"
      "  --id N --scenario FILE [--start x,y,z,yaw_deg] [--domain D] [--partition P]\n"
      "        fly a mission with gsd over DDS: register, sweep, follow plans, upload frames;\n"
      "        exits 0 when the mission completes\n"
      "  --export-scene NAME|SCENARIO.yaml OUT.ply   write a built-in scene or a scenario's "
      "scene as PLY\n"
      "  --scenario FILE --render x,y,z,yaw_deg --out depth.png   one 16-bit depth frame (mm)\n"
      "  --list-scenes                                 the built-in scene names"};
  std::vector<std::string> export_args;
  std::string scenario, render_pose, out, scene_dir;
  std::uint64_t seed = 0;
  bool list = false;
  int id = -1;
  std::string start_text, partition, log_level = "info";
  uint32_t domain = 0;
  int sweep = 6, threads = 1;
  double lease = 3.0;
  app.add_option("--export-scene", export_args, "NAME|SCENARIO.yaml OUT.ply")->expected(2);
  app.add_option("--scenario", scenario, "scenario YAML file");
  app.add_option("--render", render_pose, "x,y,z,yaw_deg: render one depth frame there");
  app.add_option("--out", out, "output PNG for --render");
  app.add_option("--scene-dir", scene_dir, "directory of real scene meshes (else GS_SCENE_DIR)");
  app.add_option("--seed", seed, "noise seed");
  app.add_flag("--list-scenes", list, "print the built-in scene names");
  app.add_option("--id", id, "UAV id (0..255): fly a mission");
  app.add_option("--start", start_text,
                 "x,y,z,yaw_deg start pose (default: the scenario's uavs[id])");
  app.add_option("--domain", domain, "DDS domain id (0..230), as given to gsd");
  app.add_option("--partition", partition, "DDS partition, as given to gsd");
  gs::protocol::DdsNetworkOptions net;
  gs::protocol::addDdsNetworkOptions(app, &net, "the station's host");
  app.add_option("--liveliness-lease", lease, "DDS liveliness lease, s (as given to gsd)")
      ->capture_default_str();
  app.add_option("--sweep", sweep, "captures of the initial yaw sweep")->capture_default_str();
  std::string state_file, security_dir;
  app.add_option("--security", security_dir,
                 "DDS Security: the fleet's key directory (`gsd keys init`); this UAV joins as "
                 "uav<id> with DIR/uav<id>/")
      ->check(CLI::ExistingDirectory);
  app.add_option("--state-file", state_file,
                 "keep pose and distance here (JSON, after every step); a restarted uav-sim "
                 "resumes from it");
  app.add_option("--threads", threads, "ray-casting threads")->capture_default_str();
  bool ros2 = false;
  std::string ros2_ns;
  app.add_flag("--ros2", ros2,
               "Speak only ROS 2 topics (rt/uav<id>/..., README: ROS 2); needs gsd --ros2 "
               "--free-running");
  app.add_option("--ros2-namespace", ros2_ns, "Prefix of the ROS 2 topics, as given to gsd");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  if (list) {
    for (const auto& n : gs::sim::builtinSceneNames()) std::cout << n << "\n";
    return 0;
  }
  if (!export_args.empty()) return exportScene(export_args[0], export_args[1], scene_dir);
  if (!render_pose.empty()) {
    if (scenario.empty() || out.empty()) {
      std::cerr << "uav-sim: --render needs --scenario FILE and --out depth.png\n";
      return 2;
    }
    return renderFrame(scenario, render_pose, out, scene_dir, seed);
  }
  if (id < 0) {
    std::cerr << "uav-sim: nothing to do; see --help\n";
    return 2;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[uav-sim " + std::to_string(id) + " %H:%M:%S.%e %^%l%$] %v");
  if (scenario.empty()) {
    std::cerr << "uav-sim: flying needs --scenario FILE\n";
    return 2;
  }
  auto s = gs::protocol::loadScenario(scenario);
  if (!s) {
    std::cerr << "uav-sim: " << s.error().message() << "\n";
    return 2;
  }
  gs::sim::UavClientConfig cfg;
  cfg.id = static_cast<uint32_t>(id);
  cfg.scenario = *s;
  cfg.seed = seed;
  cfg.scene_dir = scene_dir;
  cfg.sweep_captures = sweep;
  cfg.camera_threads = threads;
  cfg.state_file = state_file;
  cfg.ros2 = ros2;
  cfg.ros2_ns = ros2_ns;
  cfg.dds.domain_id = domain;
  cfg.dds.partition = partition;
  if (!(lease > 0.05 && lease < 3600)) {
    std::cerr << "uav-sim: --liveliness-lease must be in (0.05, 3600) s\n";
    return 2;
  }
  cfg.dds.liveliness_lease = std::chrono::milliseconds(static_cast<int64_t>(lease * 1000));
  if (auto e = gs::protocol::applyDdsNetworkOptions(net, &cfg.dds)) {
    std::cerr << "uav-sim: " << e->reason << "\n";
    return 2;
  }
  if (!security_dir.empty()) {
    cfg.dds.security_dir = security_dir;
    cfg.dds.security_identity = gs::protocol::uavIdentity(cfg.id);
  }
  if (auto e = gs::protocol::validateDdsConfig(cfg.dds)) {
    std::cerr << "uav-sim: " << e->message() << "\n";
    return 2;
  }
  if (!start_text.empty()) {
    std::vector<double> v;
    std::stringstream ss(start_text);
    std::string item;
    while (std::getline(ss, item, ',')) {
      try {
        v.push_back(std::stod(item));
      } catch (const std::exception&) {
        v.clear();
        break;
      }
    }
    if (v.size() != 4 || !std::isfinite(v[0] + v[1] + v[2] + v[3])) {
      std::cerr << "uav-sim: --start wants x,y,z,yaw_deg\n";
      return 2;
    }
    cfg.start.position = Eigen::Vector3d(v[0], v[1], v[2]);
    cfg.start.yaw = v[3] * std::numbers::pi / 180.0;
  } else if (static_cast<size_t>(id) < s->uavs.size()) {
    cfg.start.position = s->uavs[id].position;
    cfg.start.yaw = s->uavs[id].yaw_deg * std::numbers::pi / 180.0;
  } else {
    std::cerr << "uav-sim: the scenario has no start for UAV " << id << "; pass --start\n";
    return 2;
  }
  const auto& b = s->bounds;
  if ((cfg.start.position.array() < b.min.array()).any() ||
      (cfg.start.position.array() > b.max.array()).any()) {
    std::cerr << "uav-sim: start outside the scenario bounds\n";
    return 2;
  }
  return gs::sim::UavClient(cfg).run();
}
