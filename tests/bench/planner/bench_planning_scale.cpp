// Planning-scale benchmark (timed main, not a pass/fail test; issue 21 item 6): what one
// planning round costs as the site and the fleet grow. Sites of 1, 2 and 4 analytic power plants
// in a row, 75 m apart (plant_scene.h), each mapped by the first part of a mission around every
// plant, with 3 UAVs per plant (fleets of 3, 6, 12). In the steady state of a mission one frame
// arrives near the first plant and one UAV asks for a plan: the round the station then runs
// (MissionPlanner::plan: viewpoints ... allocation and paths) is timed, with the reuse of
// answers between rounds on and, in the same run, off. Prints per stage the medians and how the
// totals grow against the one-plant site.
//
// Usage: bench_planning_scale [rounds per site (5)] [largest site in plants (4)]
#include "analytic_scene.h"
#include "gs/mapping/mapper.h"
#include "gs/planner/mission_planner.h"
#include "plant_scene.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

using namespace gs;
using Clock = std::chrono::steady_clock;

namespace {

// Half the production resolution with the same field of view: at 0.3 m voxels and 8 m range a
// pixel still covers less than a fifth of a voxel, and rendering the analytic scene is what
// would otherwise take most of this benchmark's time.
constexpr int kW = 376, kH = 217;
constexpr double kSpacing = 75.0;  // [m] between plants, as ../shared/scenes/powerplant_x2_75m

struct Samples {
  std::map<std::string, std::vector<double>> stage;
  std::vector<double> total;
  void add(const planner::FleetPlan& p) {
    for (const auto& [name, ms] : p.ms_by_stage) stage[name].push_back(ms);
    total.push_back(p.ms_total);
  }
};

struct SiteResult {
  int plants = 0, uavs = 0;
  std::size_t ises = 0, viewpoints = 0, clusters = 0, blocks = 0;
  Samples reuse, full;
};

SiteResult measureSite(int plants, int rounds) {
  SiteResult out;
  out.plants = plants;
  const double half_x = 40.0 + 0.5 * (plants - 1) * kSpacing;
  mapping::Mapper::Config mc;
  mc.layer.voxel_size = 0.3;
  mc.layer.w_th = 0.3f;
  mc.layer.bounds.min = Eigen::Vector3d(-half_x, -30, 0);
  mc.layer.bounds.max = Eigen::Vector3d(half_x, 30, 20);
  mc.update_mesh = false;
  mc.integrator.num_threads = 2;
  mc.integrator.max_ray_length = 8.0;  // as gsd sets it (server/src/map_config.cpp)
  mapping::Mapper mapper(mc);
  const auto scene = bench::plantRow(plants, kSpacing);
  const mapping::CameraIntrinsics k{188, 188, kW / 2.0, kH / 2.0, 1.6, 8.0};
  for (const auto& T : bench::plantRowPoses(plants, kSpacing)) {
    mapping::testing::RenderedFrame f;
    mapping::testing::render(scene, T, k, kW, kH, &f);
    mapper.integrate(f.frame);
  }
  out.blocks = mapper.layer().numBlocks();

  planner::MissionPlannerConfig pc;  // Table I scenario 1 defaults
  pc.viewpoints.camera = planner::CameraModel::fromPinhole(kW, kH, 188, 188, 1.6, 8.0);
  pc.map_view.bounds.min = mc.layer.bounds.min;
  pc.map_view.bounds.max = mc.layer.bounds.max;
  planner::MissionPlannerConfig pc_full = pc;
  pc_full.reuse_between_rounds = false;
  planner::MissionPlanner with_reuse(pc, bench::threadsParallelFor(2));
  planner::MissionPlanner without(pc_full, bench::threadsParallelFor(2));

  // Three UAVs in front of each plant's south side, where the cameras were.
  std::vector<planner::UavPlanningInput> uavs;
  for (int c = 0; c < plants; ++c) {
    const double x0 = (c - 0.5 * (plants - 1)) * kSpacing;
    for (double dx : {-12.0, -4.0, 4.0}) {
      planner::UavPlanningInput u;
      u.id = static_cast<std::uint32_t>(uavs.size());
      u.pose.position_W = Eigen::Vector3d(x0 + dx, -14, 3);
      u.pose.yaw = 1.5708;
      u.needs_plan = true;
      uavs.push_back(u);
    }
  }
  out.uavs = static_cast<int>(uavs.size());
  // First round: every UAV asks (roadmap grown, everything computed once).
  with_reuse.plan(mapper, uavs);
  without.plan(mapper, uavs);
  // Then one UAV asks at a time; the others keep their plans.
  for (auto& u : uavs) u.needs_plan = false;
  const double x_first = -0.5 * (plants - 1) * kSpacing;
  for (int i = 0; i < rounds; ++i) {
    mapping::testing::RenderedFrame f;
    const Eigen::Vector3d eye(x_first + 30, -6.0 + 2.0 * i, 4);
    mapping::testing::render(scene, mapping::testing::lookAt(eye, eye + Eigen::Vector3d(-1, 0, 0)),
                             k, kW, kH, &f);
    const auto ir = mapper.integrate(f.frame);
    with_reuse.mapChanged(ir.changed_blocks);
    without.mapChanged(ir.changed_blocks);
    auto asking = uavs;
    asking[static_cast<std::size_t>(i) % asking.size()].needs_plan = true;
    const planner::FleetPlan a = with_reuse.plan(mapper, asking);
    const planner::FleetPlan b = without.plan(mapper, asking);
    out.reuse.add(a);
    out.full.add(b);
    out.ises = a.ises;
    out.viewpoints = a.viewpoints.size();
    out.clusters = a.clusters.size();
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const int largest = argc > 2 ? std::max(1, std::atoi(argv[2])) : 4;
  std::vector<SiteResult> sites;
  for (int plants = 1; plants <= largest; plants *= 2) {
    const auto t0 = Clock::now();
    sites.push_back(measureSite(plants, rounds));
    const SiteResult& s = sites.back();
    std::printf(
        "site %d plant(s), %d UAVs: %zu blocks, %zu ISEs, %zu viewpoints, %zu clusters "
        "(%.0f s to map and measure)\n",
        s.plants, s.uavs, s.blocks, s.ises, s.viewpoints, s.clusters,
        std::chrono::duration<double>(Clock::now() - t0).count());
    std::fflush(stdout);
  }
  std::printf("\nmedians over %d rounds, one UAV asking after one new frame [ms]:\n", rounds);
  std::printf("%-8s %-6s", "plants", "reuse");
  const auto& names = sites.front().reuse.stage;
  for (const auto& [name, v] : names) std::printf(" %13s", name.c_str());
  std::printf(" %9s %9s\n", "total", "growth");
  for (const SiteResult& s : sites) {
    for (const Samples* smp : {&s.reuse, &s.full}) {
      const Samples& base = smp == &s.reuse ? sites.front().reuse : sites.front().full;
      std::printf("%-8d %-6s", s.plants, smp == &s.reuse ? "on" : "off");
      for (const auto& [name, v] : names) {
        const auto it = smp->stage.find(name);
        std::printf(" %13.1f", it == smp->stage.end() ? 0.0 : bench::median(it->second));
      }
      std::printf(" %9.1f %8.2fx\n", bench::median(smp->total),
                  bench::median(smp->total) / bench::median(base.total));
    }
  }
  // One machine-readable record per site and reuse setting (scripts/bench_render.sh).
  for (const SiteResult& s : sites) {
    for (const Samples* smp : {&s.reuse, &s.full}) {
      const Samples& base = smp == &s.reuse ? sites.front().reuse : sites.front().full;
      std::printf(
          "BENCH {\"bench\":\"planning_scale\",\"plants\":%d,\"uavs\":%d,"
          "\"reuse\":%s,\"ises\":%zu,\"viewpoints\":%zu,\"clusters\":%zu,"
          "\"total_ms\":%.3f,\"growth\":%.3f,\"stages_ms\":{",
          s.plants, s.uavs, smp == &s.reuse ? "true" : "false", s.ises, s.viewpoints, s.clusters,
          bench::median(smp->total), bench::median(smp->total) / bench::median(base.total));
      const char* sep = "";
      for (const auto& [name, v] : smp->stage) {
        std::printf("%s\"%s\":%.3f", sep, name.c_str(), bench::median(v));
        sep = ",";
      }
      std::printf("}}\n");
    }
  }
  std::printf("\nreuse on / off (same rounds, same run):");
  for (const SiteResult& s : sites)
    std::printf(" %d plant(s) %.2f;", s.plants,
                bench::median(s.reuse.total) / bench::median(s.full.total));
  std::printf("\n");
  return 0;
}
