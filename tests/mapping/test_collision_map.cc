#include "gs/mapping/collision_map.h"

#include "grid_builder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace gs::mapping {
namespace {

constexpr int kHalf = 30;  // empty cube of voxels [-kHalf, kHalf]^3, unknown outside

class CollisionGrid : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::fill(&layer_, Index3::Constant(-kHalf), Index3::Constant(kHalf), VoxelState::kEmpty);
    testing::setState(&layer_, {0, 0, 0}, VoxelState::kOccupied);
  }
  // Brute-force distance from voxel g's centre to the nearest non-free voxel centre.
  double expected(const Index3& g, const std::vector<Index3>& obstacles) const {
    const double v = layer_.voxelSize();
    double best = cap_;
    for (int a = 0; a < 3; ++a) best = std::min(best, (kHalf + 1 - std::abs(g[a])) * v);
    for (const Index3& o : obstacles) best = std::min(best, (g - o).cast<double>().norm() * v);
    return best;
  }
  static TsdfLayer::Config config() {
    TsdfLayer::Config c;
    c.voxel_size = 0.1;
    return c;
  }
  TsdfLayer layer_{config()};
  double cap_ = 1.5;
};

TEST_F(CollisionGrid, DistancesMatchBruteForce) {
  CollisionMap map(&layer_, {cap_, false});
  map.recomputeAll();
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> idx(-kHalf - 2, kHalf + 2);
  const std::vector<Index3> obstacles = {Index3(0, 0, 0)};
  for (int i = 0; i < 2000; ++i) {
    const Index3 g(idx(rng), idx(rng), idx(rng));
    const double want =
        (g.cwiseAbs().maxCoeff() > kHalf || g == Index3::Zero()) ? 0.0 : expected(g, obstacles);
    EXPECT_NEAR(map.distance(layer_.voxelCenter(g)), want, 1e-5) << g.transpose();
  }
  EXPECT_NEAR(map.distance(layer_.voxelCenter({5, 0, 0})), 0.5, 1e-6);
  EXPECT_NEAR(map.distance(layer_.voxelCenter({3, 4, 0})), 0.5, 1e-6);
  EXPECT_EQ(map.distance(Eigen::Vector3d(50, 50, 50)), 0.0);  // never observed: unknown
}

TEST_F(CollisionGrid, IncrementalUpdateEqualsRecompute) {
  CollisionMap incremental(&layer_, {cap_, false});
  incremental.recomputeAll();
  const std::vector<Index3> added = {Index3(12, 12, 12), Index3(-20, 5, 3)};
  std::vector<BlockIndex> changed;
  for (const Index3& g : added) {
    testing::setState(&layer_, g, VoxelState::kOccupied);
    changed.push_back(TsdfLayer::blockOf(g));
  }
  testing::setState(&layer_, {0, 0, 0}, VoxelState::kEmpty);  // remove the first obstacle
  changed.push_back(TsdfLayer::blockOf({0, 0, 0}));
  incremental.update(changed);
  CollisionMap full(&layer_, {cap_, false});
  full.recomputeAll();
  for (int z = -kHalf; z <= kHalf; z += 3)
    for (int y = -kHalf; y <= kHalf; y += 2)
      for (int x = -kHalf; x <= kHalf; ++x) {
        const Eigen::Vector3d p = layer_.voxelCenter({x, y, z});
        ASSERT_EQ(incremental.distance(p), full.distance(p)) << x << " " << y << " " << z;
      }
  EXPECT_NEAR(incremental.distance(layer_.voxelCenter({12, 17, 12})), 0.5, 1e-6);
  EXPECT_NEAR(incremental.distance(layer_.voxelCenter({0, 0, 0})), 1.5, 1e-6);
}

TEST_F(CollisionGrid, TheSameDistancesOnAnyNumberOfThreads) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> idx(-kHalf, kHalf);
  for (int i = 0; i < 40; ++i)
    testing::setState(&layer_, {idx(rng), idx(rng), idx(rng)}, VoxelState::kOccupied);
  for (bool cautious : {true, false}) {
    CollisionMapConfig one{cap_, false, cautious};
    CollisionMapConfig three = one;
    three.num_threads = 3;
    CollisionMap a(&layer_, one), b(&layer_, three);
    a.recomputeAll();
    b.recomputeAll();
    for (int z = -kHalf - 2; z <= kHalf + 2; z += 2)
      for (int y = -kHalf - 2; y <= kHalf + 2; ++y)
        for (int x = -kHalf - 2; x <= kHalf + 2; ++x) {
          const Eigen::Vector3d p = layer_.voxelCenter({x, y, z});
          ASSERT_EQ(a.distance(p), b.distance(p)) << x << " " << y << " " << z;
        }
  }
}

TEST_F(CollisionGrid, SphereAndSegmentQueries) {
  CollisionMap map(&layer_, {cap_, false});
  map.recomputeAll();
  const Eigen::Vector3d obstacle = layer_.voxelCenter({0, 0, 0});
  EXPECT_TRUE(map.isSphereFree(obstacle + Eigen::Vector3d(1.2, 0, 0), 1.0));
  EXPECT_FALSE(map.isSphereFree(obstacle + Eigen::Vector3d(0.8, 0, 0), 1.0));
  EXPECT_FALSE(map.isSphereFree(Eigen::Vector3d(2.6, 0, 0), 1.0));  // unknown within 1 m
  EXPECT_FALSE(map.isSphereFree(Eigen::Vector3d(NAN, 0, 0), 0.1));
  EXPECT_FALSE(map.isSegmentFree({-1.5, 0.05, 0.05}, {1.5, 0.05, 0.05}, 0.5));
  EXPECT_TRUE(map.isSegmentFree({-1.5, 1.0, 0.05}, {1.5, 1.0, 0.05}, 0.5));
  EXPECT_FALSE(map.isSegmentFree({-1.5, 1.0, 0.05}, {1.5, 1.0, 0.05}, 1.0));
}

// Optimistic navigation: only occupied voxels are obstacles, so unknown space (observed or
// not) is measured by its distance to them.
TEST_F(CollisionGrid, OptimisticCountsOnlyOccupiedVoxels) {
  const Index3 edge(31, 0, 0);  // occupied, in the last observed block along +x
  testing::setState(&layer_, edge, VoxelState::kOccupied);
  CollisionMap map(&layer_, {cap_, false, false});
  map.recomputeAll();
  const std::vector<Index3> obstacles = {Index3(0, 0, 0), edge};
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> idx(-kHalf - 20, kHalf + 20);
  for (int i = 0; i < 2000; ++i) {
    const Index3 g(idx(rng), idx(rng), idx(rng));
    double want = cap_;
    for (const Index3& o : obstacles)
      want = std::min(want, (g - o).cast<double>().norm() * layer_.voxelSize());
    EXPECT_NEAR(map.distance(layer_.voxelCenter(g)), want, 1e-5) << g.transpose();
  }
  // In a block never observed, next to the occupied voxel of its neighbour.
  ASSERT_EQ(layer_.block(TsdfLayer::blockOf({35, 0, 0})), nullptr);
  EXPECT_NEAR(map.distance(layer_.voxelCenter({35, 0, 0})), 0.4, 1e-6);
  EXPECT_EQ(map.distance(Eigen::Vector3d(50, 50, 50)), cap_);
  EXPECT_TRUE(map.isSphereFree(Eigen::Vector3d(-2.6, 0.5, 0), 1.0));  // unknown within 1 m
  EXPECT_FALSE(map.isSphereFree(layer_.voxelCenter(edge) + Eigen::Vector3d(0, 0.8, 0), 1.0));
  EXPECT_FALSE(map.isSegmentFree({3.0, -2.0, 0.05}, {3.2, 2.0, 0.05}, 0.5));  // passes `edge`

  CollisionMap cautious(&layer_, {cap_, false, true});
  cautious.recomputeAll();
  EXPECT_FALSE(cautious.isSphereFree(Eigen::Vector3d(-2.6, 0.5, 0), 1.0));
}

TEST_F(CollisionGrid, OptimisticIncrementalUpdateEqualsRecompute) {
  CollisionMap incremental(&layer_, {cap_, false, false});
  incremental.recomputeAll();
  std::vector<BlockIndex> changed;
  for (const Index3& g : {Index3(40, 3, 3), Index3(-20, 5, 3)}) {  // one in a new block
    testing::setState(&layer_, g, VoxelState::kOccupied);
    changed.push_back(TsdfLayer::blockOf(g));
  }
  testing::setState(&layer_, {0, 0, 0}, VoxelState::kUnknown);  // no longer an obstacle
  changed.push_back(TsdfLayer::blockOf({0, 0, 0}));
  incremental.update(changed);
  CollisionMap full(&layer_, {cap_, false, false});
  full.recomputeAll();
  for (int z = -kHalf - 16; z <= kHalf + 16; z += 3)
    for (int y = -kHalf - 16; y <= kHalf + 16; y += 2)
      for (int x = -kHalf - 16; x <= kHalf + 16; ++x) {
        const Eigen::Vector3d p = layer_.voxelCenter({x, y, z});
        ASSERT_EQ(incremental.distance(p), full.distance(p)) << x << " " << y << " " << z;
      }
  EXPECT_NEAR(incremental.distance(layer_.voxelCenter({44, 3, 3})), 0.4, 1e-6);
  EXPECT_NEAR(incremental.distance(layer_.voxelCenter({0, 0, 0})), cap_, 1e-6);
}

}  // namespace
}  // namespace gs::mapping
