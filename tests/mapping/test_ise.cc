#include "gs/mapping/ise.h"

#include "analytic_scene.h"
#include "grid_builder.h"
#include "gs/mapping/tsdf_integrator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace gs::mapping {
namespace {

using testing::fill;
using testing::setState;

// 3D version of the paper's Fig. 3: a known empty slab above an occupied floor, unknown space
// beyond x > 4. The voxels at the frontier right above the floor are ISEs.
class IseGrid : public ::testing::Test {
 protected:
  void SetUp() override {
    fill(&layer_, {-4, -4, -1}, {4, 4, -1}, VoxelState::kOccupied);  // floor
    fill(&layer_, {-4, -4, 0}, {4, 4, 3}, VoxelState::kEmpty);       // free air above
    // x = 5 .. is unknown (allocated but weight 0, or unallocated).
  }
  TsdfLayer layer_;
};

TEST_F(IseGrid, AllThreeConditionsHoldAtFrontierAboveSurface) {
  EXPECT_TRUE(isIse(layer_, {4, 0, 0}));    // empty, 6-neighbour (5,0,0) unknown, floor below
  EXPECT_FALSE(isIse(layer_, {3, 0, 0}));   // b) fails: all 6-neighbours known
  EXPECT_FALSE(isIse(layer_, {4, 0, 2}));   // c) fails: no occupied voxel within N18
  EXPECT_FALSE(isIse(layer_, {4, 0, -1}));  // a) fails: occupied itself
  EXPECT_FALSE(isIse(layer_, {5, 0, 0}));   // a) fails: unknown itself
}

TEST_F(IseGrid, EighteenNeighbourhoodButNotCorners) {
  // Remove the floor under (4,0,0) except a corner neighbour: corners are not in N18.
  fill(&layer_, {3, -1, -1}, {4, 1, -1}, VoxelState::kEmpty);
  setState(&layer_, {3, 1, -1}, VoxelState::kOccupied);  // corner of (4,0,0)
  EXPECT_FALSE(isIse(layer_, {4, 0, 0}));
  setState(&layer_, {4, 1, -1}, VoxelState::kOccupied);  // edge neighbour
  EXPECT_TRUE(isIse(layer_, {4, 0, 0}));
}

TEST_F(IseGrid, UnknownMustBeFaceNeighbour) {
  // Make the face neighbour (5,0,0) known empty; only an edge neighbour (5,1,0) stays unknown.
  fill(&layer_, {5, -4, -1}, {5, 4, 3}, VoxelState::kEmpty);
  setState(&layer_, {5, 1, 0}, VoxelState::kUnknown);
  EXPECT_FALSE(isIse(layer_, {4, 0, 0}));
  EXPECT_FALSE(isIse(layer_, {5, 1, 1}));              // no occupied voxel in its N18
  setState(&layer_, {4, 0, 1}, VoxelState::kUnknown);  // face neighbour above
  EXPECT_TRUE(isIse(layer_, {4, 0, 0}));
}

TEST_F(IseGrid, MissionBoundsExcludeIses) {
  TsdfLayer::Config c;
  c.bounds.min = Eigen::Vector3d(-10, -10, -10);
  c.bounds.max = Eigen::Vector3d(4 * 0.3, 10, 10);  // (4,0,0) centre at x = 1.35 is outside
  TsdfLayer bounded(c);
  fill(&bounded, {-4, -4, -1}, {4, 4, -1}, VoxelState::kOccupied);
  fill(&bounded, {-4, -4, 0}, {4, 4, 3}, VoxelState::kEmpty);
  EXPECT_FALSE(isIse(bounded, {4, 0, 0}));
  EXPECT_TRUE(isIse(layer_, {4, 0, 0}));
}

TEST_F(IseGrid, ScannedElement) {
  EXPECT_TRUE(isScannedElement(layer_, {0, 0, 0}));
  EXPECT_FALSE(isScannedElement(layer_, {4, 0, 0}));
  EXPECT_FALSE(isScannedElement(layer_, {0, 0, 3}));  // (0,0,4) unknown
}

TEST_F(IseGrid, ViewDirectionPointsAwayFromOccupiedSide) {
  fill(&layer_, {5, -4, -1}, {8, 4, -1}, VoxelState::kOccupied);  // floor under unknown too
  const Eigen::Vector3d n = iseViewDirection(layer_, {4, 0, 0});
  EXPECT_GT(n.z(), 0.0);  // floor below: look from above
  EXPECT_NEAR(n.x(), 0.0, 1e-9);
  EXPECT_NEAR(n.y(), 0.0, 1e-9);
  // Nine occupied below (w' = -W_th) and 17 others (+W_th): analytic value of the z component.
  const double w = layer_.config().w_th;
  const double s2 = 1.0 / std::sqrt(2.0), s3 = 1.0 / std::sqrt(3.0);
  const double below = 1.0 + 4 * s2 + 4 * s3;  // sum of -dz/|d| over the 9 lower neighbours
  EXPECT_NEAR(n.z(), 2.0 * w * below, 1e-9);
}

TEST_F(IseGrid, FrontierDirectionRunsAlongTheSurfaceTowardsItsUnknownPart) {
  // Seen floor for x <= 4, unseen beyond: along the floor (+x), not up along n_v.
  const Eigen::Vector3d n = iseViewDirection(layer_, {4, 0, 0});
  const Eigen::Vector3d t = iseFrontierDirection(layer_, {4, 0, 0}, n);
  EXPECT_NEAR(t.norm(), 1.0, 1e-9);
  EXPECT_NEAR(t.dot(n.normalized()), 0.0, 1e-9);
  // n_v leans towards the unknown floor (its neighbours there are not occupied), so the
  // direction is the +x tangent of n_v in the xz plane, not +x itself.
  ASSERT_GT(n.x(), 0.0);
  EXPECT_TRUE(t.isApprox(Eigen::Vector3d(n.z(), 0.0, -n.x()).normalized(), 1e-9)) << t.transpose();
  EXPECT_GT(t.x(), 0.9);
  // A frontier running the other way: unknown for y >= 3 instead.
  TsdfLayer other;
  fill(&other, {-4, -4, -1}, {4, 2, -1}, VoxelState::kOccupied);
  fill(&other, {-4, -4, 0}, {4, 2, 3}, VoxelState::kEmpty);
  const Eigen::Vector3d n2 = iseViewDirection(other, {0, 2, 0});
  EXPECT_GT(iseFrontierDirection(other, {0, 2, 0}, n2).y(), 0.9);
}

TEST_F(IseGrid, FrontierDirectionIsZeroWhenNothingStandsOut) {
  // Deep inside the known slab: the only unknown voxels within reach are under the one-voxel
  // floor, i.e. inside the solid, and they are balanced around the voxel anyway.
  const GlobalVoxelIndex inner{0, 0, 0};
  EXPECT_TRUE(iseFrontierDirection(layer_, inner, iseViewDirection(layer_, inner)).isZero());
  // Unknown all around (a voxel floating in unknown space): balanced, so zero.
  TsdfLayer lone;
  setState(&lone, {0, 0, 0}, VoxelState::kEmpty);
  EXPECT_TRUE(iseFrontierDirection(lone, {0, 0, 0}, Eigen::Vector3d::UnitZ()).isZero());
  // Degenerate input.
  const Eigen::Vector3d n = iseViewDirection(layer_, {4, 0, 0});
  EXPECT_TRUE(iseFrontierDirection(layer_, {4, 0, 0}, Eigen::Vector3d::Zero()).isZero());
  EXPECT_TRUE(iseFrontierDirection(layer_, {4, 0, 0}, n, 0).isZero());
  EXPECT_TRUE(iseFrontierDirection(layer_, {4, 0, 0}, Eigen::Vector3d(NAN, 0.0, 1.0)).isZero());
}

TEST(IseTracker, IncrementalEqualsFullRecomputeAfterRandomFrames) {
  testing::AnalyticScene scene;
  scene.planes.push_back({Eigen::Vector3d(0, 0, 1), 0.0});
  scene.boxes.push_back({Eigen::Vector3d(3, -1, 0), Eigen::Vector3d(5, 1, 2.5)});
  scene.spheres.push_back({Eigen::Vector3d(-2, 3, 1), 0.8});
  TsdfLayer::Config lc;
  lc.voxel_size = 0.2;
  lc.bounds.min = Eigen::Vector3d(-6, -6, -1);
  lc.bounds.max = Eigen::Vector3d(6, 6, 4);
  TsdfLayer layer(lc);
  TsdfIntegrator integrator(&layer);
  IseTracker tracker(&layer);
  const auto sub = tracker.subscribe();
  std::vector<GlobalVoxelIndex> mirror;  // rebuilt only from poll() deltas
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-5.0, 5.0), height(0.5, 3.0);
  const auto k = testing::defaultIntrinsics(120, 70, 60, 0.3, 6.0);
  for (int frame = 0; frame < 8; ++frame) {
    const Eigen::Vector3d eye(pos(rng), pos(rng), height(rng));
    const Eigen::Vector3d target(pos(rng) * 0.5, pos(rng) * 0.5, 0.5);
    testing::RenderedFrame f;
    testing::render(scene, testing::lookAt(eye, target), k, 120, 70, &f);
    const IntegrationResult r = integrator.integrate(f.frame);
    ASSERT_TRUE(r.ok());
    tracker.update(r.changed_blocks);
    const IseDelta d = tracker.poll(sub);
    for (const auto& v : d.removed) {
      auto it = std::find(mirror.begin(), mirror.end(), v);
      ASSERT_NE(it, mirror.end());
      mirror.erase(it);
    }
    mirror.insert(mirror.end(), d.added.begin(), d.added.end());
    std::sort(mirror.begin(), mirror.end(), Index3Less());

    // Brute force over every allocated voxel (and its shell) with the slow reference test.
    std::vector<GlobalVoxelIndex> expected;
    for (const BlockIndex& b : layer.blockIndices())
      for (int z = 0; z < kBlockSide; ++z)
        for (int y = 0; y < kBlockSide; ++y)
          for (int x = 0; x < kBlockSide; ++x) {
            const auto g = TsdfLayer::globalOf(b, x, y, z);
            if (isIse(layer, g)) expected.push_back(g);
          }
    std::sort(expected.begin(), expected.end(), Index3Less());
    ASSERT_EQ(tracker.ises(), expected) << "frame " << frame;
    ASSERT_EQ(mirror, expected) << "frame " << frame;
    ASSERT_EQ(tracker.size(), expected.size());
  }
  EXPECT_GT(tracker.size(), 10u);
  IseTracker full(&layer);
  full.recomputeAll();
  EXPECT_EQ(full.ises(), tracker.ises());
}

TEST(IseTracker, PollReportsNetChangesOnly) {
  TsdfLayer layer;
  IseTracker tracker(&layer);
  fill(&layer, {0, 0, -1}, {3, 3, -1}, VoxelState::kOccupied);
  fill(&layer, {0, 0, 0}, {3, 3, 0}, VoxelState::kEmpty);
  const auto sub = tracker.subscribe();
  tracker.recomputeAll();
  IseDelta d = tracker.poll(sub);
  EXPECT_FALSE(d.added.empty());
  EXPECT_TRUE(d.removed.empty());
  EXPECT_TRUE(tracker.poll(sub).added.empty());
  // Close the frontier above (0,0,0): it is no longer an ISE... then reopen it: no net change.
  const std::size_t before = tracker.size();
  fill(&layer, {-1, -1, -1}, {4, 4, 1}, VoxelState::kEmpty);
  fill(&layer, {0, 0, -1}, {3, 3, -1}, VoxelState::kOccupied);
  tracker.update(layer.blockIndices());
  fill(&layer, {-1, -1, 1}, {4, 4, 1}, VoxelState::kUnknown);
  fill(&layer, {-1, -1, -1}, {-1, 4, 0}, VoxelState::kUnknown);
  fill(&layer, {4, -1, -1}, {4, 4, 0}, VoxelState::kUnknown);
  fill(&layer, {-1, -1, -1}, {4, -1, 0}, VoxelState::kUnknown);
  fill(&layer, {-1, 4, -1}, {4, 4, 0}, VoxelState::kUnknown);
  tracker.update(layer.blockIndices());
  d = tracker.poll(sub);
  EXPECT_EQ(tracker.size(), before);
  EXPECT_TRUE(d.added.empty());
  EXPECT_TRUE(d.removed.empty());
}

}  // namespace
}  // namespace gs::mapping
