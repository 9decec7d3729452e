// Planning-round benchmark (timed main, not a pass/fail test). Builds a mid-mission map of a
// power-plant-like scene at 0.3 m (hall, annex, roof unit, five flues, gantry, tank, pipe;
// 65 x 42 x 15 m) by integrating analytic depth frames along the south and west sides, then runs
// full planning rounds: viewpoints, aggregation, gain, roadmap update, distances, clustering and
// cluster links. Prints the scene figures, ms per stage (medians) and the ratios against the
// same round on 1 thread and against a cold round (fresh roadmap), all measured in this run.
#include "analytic_scene.h"
#include "gs/mapping/mapper.h"
#include "gs/planner/round.h"
#include "plant_scene.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

using namespace gs;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kW = 752, kH = 434;
using bench::median;
using bench::missionSoFar;
using bench::powerPlant;
using bench::threadsParallelFor;

struct StageSamples {
  std::vector<double> viewpoints, aggregation, gain, roadmap, distances, clustering, links, total;
  void add(const planner::RoundTiming& t) {
    viewpoints.push_back(t.viewpoints);
    aggregation.push_back(t.aggregation);
    gain.push_back(t.gain);
    roadmap.push_back(t.roadmap);
    distances.push_back(t.distances);
    clustering.push_back(t.clustering);
    links.push_back(t.cluster_links);
    total.push_back(t.total);
  }
  void print(const char* name) const {
    std::printf(
        "%-22s viewpoints %6.1f  aggregation %5.1f  gain %6.1f  roadmap %6.1f  "
        "distances %6.1f  clustering %5.1f  links %6.1f  | total %7.1f ms\n",
        name, median(viewpoints), median(aggregation), median(gain), median(roadmap),
        median(distances), median(clustering), median(links), median(total));
    std::printf(
        "BENCH {\"bench\":\"round\",\"case\":\"%s\",\"viewpoints_ms\":%.3f,"
        "\"aggregation_ms\":%.3f,\"gain_ms\":%.3f,\"roadmap_ms\":%.3f,\"distances_ms\":%.3f,"
        "\"clustering_ms\":%.3f,\"links_ms\":%.3f,\"total_ms\":%.3f,\"rounds\":%zu}\n",
        name, median(viewpoints), median(aggregation), median(gain), median(roadmap),
        median(distances), median(clustering), median(links), median(total), total.size());
  }
};

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  mapping::Mapper::Config mc;
  mc.layer.voxel_size = 0.3;
  mc.layer.w_th = 0.3f;
  mc.layer.bounds.min = Eigen::Vector3d(-40, -30, 0);
  mc.layer.bounds.max = Eigen::Vector3d(40, 30, 20);
  mc.update_mesh = false;
  mc.integrator.num_threads = 2;
  mapping::Mapper mapper(mc);
  const auto scene = powerPlant();
  const mapping::CameraIntrinsics k{376, 376, kW / 2.0, kH / 2.0, 1.6, 8.0};
  const auto t_map = Clock::now();
  const std::vector<Eigen::Isometry3d> frames = missionSoFar();
  for (const auto& T : frames) {
    mapping::testing::RenderedFrame f;
    mapping::testing::render(scene, T, k, kW, kH, &f);
    const auto r = mapper.integrate(f.frame);
    if (!r.ok()) std::fprintf(stderr, "frame refused: %s\n", r.status.message.c_str());
  }
  const double map_s = std::chrono::duration<double>(Clock::now() - t_map).count();
  const std::vector<mapping::GlobalVoxelIndex> ise_voxels = mapper.ises().ises();
  const std::vector<planner::IseInput> ises = planner::makeIseInputs(mapper.layer(), ise_voxels);

  planner::LayerMapView::Config vc;
  vc.collision_radius = 1.0;
  vc.min_altitude = 0.5;
  vc.bounds = mc.layer.bounds;
  const planner::LayerMapView view(&mapper.layer(), &mapper.collision(), vc);
  planner::RoundConfig rc;  // Table I scenario 1 defaults
  rc.roadmap.bounds = vc.bounds;
  // UAVs in front of where the cameras were (behind them nothing was seen).
  const std::vector<planner::UavState> uavs = {{1, Eigen::Vector3d(-12, -14, 3), 1.5708, 1.0},
                                               {2, Eigen::Vector3d(-4, -14, 3), 1.5708, 1.0},
                                               {3, Eigen::Vector3d(4, -14, 3), 1.5708, 1.0}};

  {
    std::size_t steep = 0, steep_rem = 0;
    planner::ViewpointConfig vcfg;
    planner::LayerMapView::Config c2;
    c2.bounds = mc.layer.bounds;
    const planner::LayerMapView v2(&mapper.layer(), &mapper.collision(), c2);
    const auto vr = planner::generateViewpoints(v2, ises, vcfg);
    std::vector<bool> rem(ises.size(), false);
    for (auto i : vr.unreachable) rem[i] = true;
    std::size_t nominal_free = 0;
    for (std::size_t i = 0; i < ises.size(); ++i) {
      const bool st = std::abs(ises[i].n_v.normalized().z()) > 0.7;
      steep += st;
      steep_rem += st && rem[i];
      nominal_free += v2.isPoseFree(ises[i].position_W + 4.7 * ises[i].n_v.normalized());
    }
    std::printf(
        "ISEs with near-vertical n_v (floors, roofs): %zu, of which without a pose: %zu; "
        "nominal pose free for %zu ISEs\n",
        steep, steep_rem, nominal_free);
  }
  std::printf("map: %zu frames integrated in %.1f s, %zu blocks, %zu ISEs\n", frames.size(), map_s,
              mapper.layer().numBlocks(), ises.size());

  // Cold: a fresh planner (roadmap grown and validated from scratch), 2 threads.
  StageSamples cold;
  planner::RoundResult last;
  for (int i = 0; i < std::max(1, reps / 2); ++i) {
    planner::RoundPlanner p(&view, rc);
    last = p.run(ises, uavs, threadsParallelFor(2));
    if (!last.status.ok()) {
      std::fprintf(stderr, "round failed: %s\n", last.status.message.c_str());
      return 1;
    }
    cold.add(last.ms);
  }
  // Warm: the roadmap kept from a previous round (the steady state of a mission).
  StageSamples warm1, warm2;
  planner::RoundPlanner planner(&view, rc);
  planner.run(ises, uavs, threadsParallelFor(2));
  for (int i = 0; i < reps; ++i) {
    warm2.add(planner.run(ises, uavs, threadsParallelFor(2)).ms);
    warm1.add(planner.run(ises, uavs, {}).ms);
  }
  last = planner.run(ises, uavs, threadsParallelFor(2));
  // Steady state of a mission: one more frame arrives, its changed blocks invalidate the
  // roadmap locally, and the next round runs on the updated ISE set.
  std::vector<double> invalidate_ms, after_frame_ms;
  std::size_t invalidated = 0, changed = 0;
  for (int i = 0; i < reps; ++i) {
    mapping::testing::RenderedFrame f;
    const Eigen::Vector3d eye(30, -6.0 + 2.0 * i, 4);
    mapping::testing::render(scene, mapping::testing::lookAt(eye, eye + Eigen::Vector3d(-1, 0, 0)),
                             k, kW, kH, &f);
    const auto ir = mapper.integrate(f.frame);
    const auto t0 = Clock::now();
    planner.mapChanged(ir.changed_blocks, mapper.layer().blockSize());
    invalidate_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    const std::vector<planner::IseInput> now =
        planner::makeIseInputs(mapper.layer(), mapper.ises().ises());
    const planner::RoundResult ra = planner.run(now, uavs, threadsParallelFor(2));
    after_frame_ms.push_back(ra.ms.total);
    invalidated = ra.roadmap.invalidated_edges;
    changed = ir.changed_blocks.size();
  }
  std::size_t merged_sources = 0, nominal = 0;
  for (const auto& v : last.viewpoints) {
    merged_sources += v.source_ises.size();
    nominal += v.nominal ? 1 : 0;
  }
  double mean_seen = 0;
  for (const auto& s : last.visible)
    mean_seen += double(s.size()) / std::max<std::size_t>(1, last.visible.size());
  std::printf(
      "round: %zu ISEs, C_rem %zu, poses %zu before / %zu after aggregation (%zu nominal), "
      "%zu unreached, %zu clusters (%zu grown), mean |C_q| %.1f\n",
      ises.size(), last.unreachable_ises.size(), merged_sources, last.viewpoints.size(), nominal,
      last.unreached_viewpoints.size(), last.clusters.size(), last.grown_isolated, mean_seen);
  std::printf(
      "roadmap: %zu milestones, %zu edges, %zu queries, %zu query edges, %zu edges "
      "validated\n",
      last.roadmap.milestones, last.roadmap.edges, last.roadmap.queries, last.roadmap.query_edges,
      last.roadmap.validated_edges);
  std::printf("medians over %d rounds:\n", reps);
  cold.print("cold, 2 threads");
  warm1.print("warm, 1 thread");
  warm2.print("warm, 2 threads");
  std::printf(
      "after a new frame (%zu changed blocks, %zu roadmap edges invalidated): "
      "invalidate %.2f ms, round %.1f ms (medians)\n",
      changed, invalidated, median(invalidate_ms), median(after_frame_ms));
  std::printf(
      "ratios: warm 1 thread / 2 threads = %.2f; cold / warm (2 threads) = %.2f; "
      "target warm 2 threads <= 500 ms: %s\n",
      median(warm1.total) / median(warm2.total), median(cold.total) / median(warm2.total),
      median(warm2.total) <= 500.0 ? "met" : "NOT met");
  std::printf(
      "BENCH {\"bench\":\"round_after_frame\",\"changed_blocks\":%zu,"
      "\"invalidated_edges\":%zu,\"invalidate_ms\":%.3f,\"round_ms\":%.3f}\n",
      changed, invalidated, median(invalidate_ms), median(after_frame_ms));
  return 0;
}
