// Incremental rounds (round_cache.h): a planner that keeps viewpoints and line-of-sight answers
// between rounds must decide exactly what a planner recomputing everything decides, on a map
// that grows frame by frame, with ISE sets that change between rounds as a mission's do.
#include "gs/planner/round.h"

#include "analytic_scene.h"
#include "gs/mapping/mapper.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

namespace gs::planner {
namespace {

constexpr int kW = 160, kH = 120;

// A street of buildings 60 m long: a frame changes the map only around its camera, so most of
// the street keeps its answers from one round to the next.
mapping::testing::AnalyticScene street() {
  mapping::testing::AnalyticScene s;
  using B = mapping::testing::Box;
  s.planes.push_back({Eigen::Vector3d(0, 0, 1), 0.0});
  for (int i = 0; i < 5; ++i) {
    const double x = -30.0 + 12.0 * i;
    s.boxes.push_back(B{{x, 2, 0}, {x + 7, 6, 3.0 + i % 3}});  // north side
  }
  s.boxes.push_back(B{{-20, -4.1, 0}, {10, -4.0, 2.5}});   // a 10 cm wall on the south side
  s.spheres.push_back({Eigen::Vector3d(22, -6, 2), 1.5});  // a tank
  return s;
}

bool sameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

// Everything a round decides, compared exactly (doubles bit for bit).
void expectSameRound(const RoundResult& a, const RoundResult& b, int round) {
  SCOPED_TRACE("round " + std::to_string(round));
  ASSERT_EQ(a.status.ok(), b.status.ok());
  EXPECT_EQ(a.unreachable_ises, b.unreachable_ises);
  ASSERT_EQ(a.viewpoints.size(), b.viewpoints.size());
  for (std::size_t i = 0; i < a.viewpoints.size(); ++i) {
    EXPECT_TRUE(sameBits(a.viewpoints[i].pose.position_W, b.viewpoints[i].pose.position_W)) << i;
    EXPECT_EQ(a.viewpoints[i].pose.yaw, b.viewpoints[i].pose.yaw) << i;
    EXPECT_EQ(a.viewpoints[i].source_ises, b.viewpoints[i].source_ises) << i;
    EXPECT_EQ(a.viewpoints[i].nominal, b.viewpoints[i].nominal) << i;
  }
  EXPECT_EQ(a.visible, b.visible);
  EXPECT_EQ(a.unreached_ises, b.unreached_ises);
  EXPECT_EQ(a.uav_distance, b.uav_distance);
  ASSERT_EQ(a.clusters.size(), b.clusters.size());
  for (std::size_t c = 0; c < a.clusters.size(); ++c) {
    EXPECT_EQ(a.clusters[c].viewpoints, b.clusters[c].viewpoints);
    EXPECT_EQ(a.clusters[c].covered, b.clusters[c].covered);
    EXPECT_EQ(a.clusters[c].member_distance, b.clusters[c].member_distance);
  }
  ASSERT_EQ(a.cluster_links.size(), b.cluster_links.size());
  for (std::size_t i = 0; i < a.cluster_links.size(); ++i) {
    EXPECT_EQ(a.cluster_links[i].distance, b.cluster_links[i].distance);
    EXPECT_EQ(a.cluster_links[i].entry_viewpoint, b.cluster_links[i].entry_viewpoint);
    EXPECT_EQ(a.cluster_links[i].exit_viewpoint, b.cluster_links[i].exit_viewpoint);
  }
}

struct Case {
  unsigned seed;
  double frontier_shift;
  double unknown_clearance;
};

class RoundCacheEquivalence : public ::testing::TestWithParam<Case> {};

TEST_P(RoundCacheEquivalence, IncrementalRoundsEqualFullRecomputation) {
  const Case tc = GetParam();
  mapping::Mapper::Config mc;
  mc.layer.voxel_size = 0.3;
  mc.layer.bounds.min = Eigen::Vector3d(-36, -12, 0);
  mc.layer.bounds.max = Eigen::Vector3d(36, 12, 8);
  mc.update_mesh = false;
  mc.surface_collision = tc.unknown_clearance >= 0.0;
  mapping::Mapper mapper(mc);
  const auto scene = street();
  const mapping::CameraIntrinsics k{80, 80, kW / 2.0, kH / 2.0, 1.6, 8.0};

  LayerMapView::Config vc;
  vc.collision_radius = 1.0;
  vc.unknown_clearance = tc.unknown_clearance;
  vc.bounds = mc.layer.bounds;
  const LayerMapView view(&mapper.layer(), &mapper.collision(), vc, mapper.surfaceCollision(),
                          &mapper.hits());
  RoundConfig rc;
  rc.roadmap.bounds = vc.bounds;
  rc.roadmap.seed = tc.seed;
  rc.viewpoints.frontier_shift = tc.frontier_shift;
  RoundConfig full = rc;
  full.reuse_between_rounds = false;
  RoundPlanner incremental(&view, rc), recomputing(&view, full);
  ASSERT_TRUE(incremental.status().ok()) << incremental.status().message;

  std::mt19937 rng(tc.seed);
  std::uniform_real_distribution<double> angle(-3.14159, 3.14159), unit(0.0, 1.0);
  std::size_t kept = 0, sight_kept = 0, rounds = 0;
  for (int frame = 0; frame < 24; ++frame) {
    // A camera in the street, looking at one side or the other.
    const double x = -30.0 + 60.0 * unit(rng), z = 1.5 + 3.0 * unit(rng);
    const bool north = unit(rng) > 0.4;
    const Eigen::Vector3d eye(x, north ? -1.0 : 0.0, z);
    const Eigen::Vector3d target(x + 4.0 * unit(rng) - 2.0, north ? 4.0 : -6.0, 1.5);
    mapping::testing::RenderedFrame f;
    mapping::testing::render(scene, mapping::testing::lookAt(eye, target), k, kW, kH, &f);
    const auto result = mapper.integrate(f.frame);
    ASSERT_TRUE(result.ok()) << result.status.message;
    incremental.mapChanged(result.changed_blocks, mapper.layer().blockSize());
    recomputing.mapChanged(result.changed_blocks, mapper.layer().blockSize());
    if (frame < 3 || frame % 2 == 1) continue;  // rounds after some frames, as in a mission

    const std::vector<UavState> uavs = {{0, eye, 0.0, 1.0}};
    // Sometimes a second round on the same map (another UAV asking), with another ISE subset.
    for (int again = 0; again < (frame % 4 == 0 ? 2 : 1); ++again) {
      // A mission's ISE set also changes without the map: ISEs held by UAVs keeping their
      // plans, or given up, leave the round and come back.
      std::vector<mapping::GlobalVoxelIndex> ises;
      for (const auto& v : mapper.ises().ises())
        if (unit(rng) > 0.2) ises.push_back(v);
      const auto inputs = makeIseInputs(mapper.layer(), ises, tc.frontier_shift > 0.0 ? 2 : 0);
      const RoundResult a = incremental.run(inputs, uavs);
      const RoundResult b = recomputing.run(inputs, uavs);
      expectSameRound(a, b, frame);
      ++rounds;
      kept += a.reuse.viewpoints_kept;
      sight_kept += a.reuse.sight_lines_kept;
      EXPECT_EQ(a.reuse.viewpoints_kept + a.reuse.viewpoints_computed, inputs.size());
      EXPECT_EQ(b.reuse.viewpoints_kept, 0u);
    }
  }
  EXPECT_GE(rounds, 4u);
  // The equivalence is worth something only if answers were actually reused.
  EXPECT_GT(kept, 0u);
  EXPECT_GT(sight_kept, 0u);
}

INSTANTIATE_TEST_SUITE_P(Frames, RoundCacheEquivalence,
                         ::testing::Values(Case{1, 0.0, -1.0}, Case{7, 0.3, -1.0},
                                           Case{11, 0.0, 0.5}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           const Case& c = info.param;
                           return "Seed" + std::to_string(c.seed) +
                                  (c.frontier_shift > 0.0 ? "FrontierShift" : "") +
                                  (c.unknown_clearance >= 0.0 ? "UnknownClearance" : "");
                         });

}  // namespace
}  // namespace gs::planner
