// gs-eval: evaluates a reconstructed mesh against the ground truth (coverage, signed error).
#include <CLI/CLI.hpp>
#include <iostream>
#include <sstream>

#include "gs/protocol/scenario.h"
#include "gs/sim/eval.h"
#include "gs/sim/mesh_io.h"

namespace {

bool parseNumbers(const std::string& text, std::size_t n, std::vector<double>& out) {
  std::stringstream ss(text);
  std::string item;
  out.clear();
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (used != item.size()) return false;
    } catch (const std::exception&) {
      return false;
    }
  }
  return out.size() == n;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "gs-eval: compare a reconstructed mesh with the ground truth. Samples the ground truth "
      "densely (spacing <= voxel/3), keeps what a UAV camera could see from a collision-free "
      "position inside the bounds, then reports coverage within e_max = voxel*sqrt(3)/2, the "
      "signed error along the normal (mean, std, RMSE), the cloud-to-mesh mean and the share "
      "of spurious reconstructed surface."};
  std::string gt_file, rec_file, bounds_text, range_text, cloud_out, scenario_file;
  double voxel = 0.0, radius = 0.0, spacing = 0.0;
  bool json = false;
  int threads = 0;
  std::uint64_t seed = 1;
  app.add_option("--gt", gt_file, "ground-truth mesh (any Assimp format)")->required();
  app.add_option("--mesh", rec_file, "reconstructed mesh (PLY, ...)")->required();
  app.add_option("--voxel", voxel, "voxel size r_v (m); required unless --scenario gives it");
  app.add_option("--bounds", bounds_text,
                 "minx,miny,minz,maxx,maxy,maxz: volume the camera may be in (default: the GT "
                 "box grown by the max range, floor at the GT's floor)");
  app.add_option("--range", range_text, "min,max camera depth range (m), default 1,8");
  app.add_option("--radius", radius, "collision radius (m), default 1");
  app.add_option("--spacing", spacing, "sample spacing (m), default voxel/3");
  app.add_option("--scenario", scenario_file,
                 "take voxel, bounds, range and collision radius from this scenario file");
  app.add_option("--threads", threads, "worker threads (0 = all cores)");
  app.add_option("--seed", seed, "sampling seed");
  app.add_option("--cloud-out", cloud_out,
                 "write the visible GT samples with their signed error (.pcd or .ply)");
  app.add_flag("--json", json, "print JSON instead of a table");
  CLI11_PARSE(app, argc, argv);

  gs::sim::EvalConfig cfg;
  if (!scenario_file.empty()) {
    auto s = gs::protocol::loadScenario(scenario_file);
    if (!s) {
      std::cerr << "gs-eval: " << scenario_file << ": " << s.error().message() << "\n";
      return 2;
    }
    cfg = gs::sim::evalConfigFor(*s);
  } else if (voxel <= 0.0) {
    std::cerr << "gs-eval: --voxel (> 0) or --scenario is required\n";
    return 2;
  }
  cfg.threads = threads;
  cfg.seed = seed;
  cfg.sample_spacing = spacing;
  cfg.keep_samples = !cloud_out.empty();
  if (voxel > 0.0) cfg.voxel = voxel;
  if (radius > 0.0) cfg.collision_radius = radius;
  std::vector<double> v;
  if (!bounds_text.empty()) {
    if (!parseNumbers(bounds_text, 6, v) || v[3] <= v[0] || v[4] <= v[1] || v[5] <= v[2]) {
      std::cerr << "gs-eval: --bounds wants minx,miny,minz,maxx,maxy,maxz with max > min\n";
      return 2;
    }
    cfg.bounds =
        Eigen::AlignedBox3d(Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5]));
  }
  if (!range_text.empty()) {
    if (!parseNumbers(range_text, 2, v) || !(v[0] > 0 && v[1] > v[0])) {
      std::cerr << "gs-eval: --range wants min,max with 0 < min < max\n";
      return 2;
    }
    cfg.min_range = v[0];
    cfg.max_range = v[1];
  }

  auto gt = gs::sim::loadMesh(gt_file);
  if (!gt) {
    std::cerr << "gs-eval: --gt: " << gt.error().reason << "\n";
    return 2;
  }
  auto rec = gs::sim::loadMesh(rec_file);
  if (!rec) {
    std::cerr << "gs-eval: --mesh: " << rec.error().reason << "\n";
    return 2;
  }
  auto result = gs::sim::evaluate(*gt, *rec, cfg);
  if (!result) {
    std::cerr << "gs-eval: " << result.error().message() << "\n";
    return 1;
  }
  std::cout << (json ? gs::sim::evalResultJson(*result) + "\n" : gs::sim::evalResultTable(*result));
  if (!cloud_out.empty()) {
    if (auto err = gs::sim::writeEvalCloud(*result, cloud_out)) {
      std::cerr << "gs-eval: --cloud-out: " << err->message() << "\n";
      return 1;
    }
  }
  return 0;
}
