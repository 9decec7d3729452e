// uav-sim: the simulated UAV process. Today: scene export and single depth-frame rendering.
// Flying a mission over DDS (register with gsd, fly assigned paths, upload frames) is added
// as another mode beside these, sharing the scene/camera/kinematics set-up below.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "gs/protocol/scenario.h"
#include "gs/sim/depth_camera.h"
#include "gs/sim/frames.h"
#include "gs/sim/mesh_io.h"
#include "gs/sim/scenes.h"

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
      "kinematics on a sim clock).\nModes available now:\n"
      "  --export-scene NAME|SCENARIO.yaml OUT.ply   write a built-in scene or a scenario's "
      "scene as PLY\n"
      "  --scenario FILE --render x,y,z,yaw_deg --out depth.png   one 16-bit depth frame (mm)\n"
      "  --list-scenes                                 the built-in scene names\n"
      "Not yet: flying a mission with gsd over DDS (registration, path following, frame "
      "upload)."};
  std::vector<std::string> export_args;
  std::string scenario, render_pose, out, scene_dir;
  std::uint64_t seed = 0;
  bool list = false;
  app.add_option("--export-scene", export_args, "NAME|SCENARIO.yaml OUT.ply")->expected(2);
  app.add_option("--scenario", scenario, "scenario YAML file");
  app.add_option("--render", render_pose, "x,y,z,yaw_deg: render one depth frame there");
  app.add_option("--out", out, "output PNG for --render");
  app.add_option("--scene-dir", scene_dir, "directory of real scene meshes (else GS_SCENE_DIR)");
  app.add_option("--seed", seed, "noise seed");
  app.add_flag("--list-scenes", list, "print the built-in scene names");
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
  std::cerr << "uav-sim: nothing to do (flying with gsd over DDS is not implemented yet); see "
               "--help\n";
  return 2;
}
