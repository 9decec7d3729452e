#include "gs/mapping/ray_cast.h"

#include "grid_builder.h"

#include <gtest/gtest.h>

#include <vector>

namespace gs::mapping {
namespace {

TEST(TraverseGrid, VisitsEveryCellOnceInOrder) {
  std::vector<Index3> cells;
  traverseGrid(Eigen::Vector3d(0.05, 0.05, 0.05), Eigen::Vector3d(0.95, 0.35, 0.05), 0.1,
               [&](const Index3& c, double t0, double t1) {
                 EXPECT_LE(t0, t1);
                 cells.push_back(c);
                 return true;
               });
  ASSERT_FALSE(cells.empty());
  EXPECT_EQ(cells.front(), Index3(0, 0, 0));
  EXPECT_EQ(cells.back(), Index3(9, 3, 0));
  for (std::size_t i = 1; i < cells.size(); ++i) {
    EXPECT_EQ((cells[i] - cells[i - 1]).cwiseAbs().sum(), 1);  // 6-connected steps
  }
  EXPECT_EQ(cells.size(), 13u);  // 9 steps in x + 3 in y + the start cell
}

TEST(CastRay, ReportsFirstOccupiedVoxel) {
  TsdfLayer::Config c;
  c.voxel_size = 0.1;
  TsdfLayer layer(c);
  testing::fill(&layer, {-20, -2, -2}, {20, 2, 2}, VoxelState::kEmpty);
  testing::setState(&layer, {5, 0, 0}, VoxelState::kOccupied);
  testing::setState(&layer, {8, 0, 0}, VoxelState::kOccupied);
  const RayHit hit = castRay(layer, {-1.0, 0.05, 0.05}, {1.5, 0.05, 0.05});
  ASSERT_TRUE(hit.hit);
  EXPECT_EQ(hit.voxel, Index3(5, 0, 0));
  EXPECT_NEAR(hit.distance, 1.5, 1e-9);
  EXPECT_EQ(hit.state, VoxelState::kOccupied);
  EXPECT_FALSE(castRay(layer, {-1.0, 0.05, 0.05}, {0.45, 0.05, 0.05}).hit);
  // Unknown space beyond y = 0.3 blocks only when asked.
  EXPECT_FALSE(castRay(layer, {0.05, 0.05, 0.05}, {0.05, 0.9, 0.05}).hit);
  RayCastOptions o;
  o.stop_at_unknown = true;
  const RayHit u = castRay(layer, {0.05, 0.05, 0.05}, {0.05, 0.9, 0.05}, o);
  ASSERT_TRUE(u.hit);
  EXPECT_EQ(u.voxel, Index3(0, 3, 0));
  EXPECT_EQ(u.state, VoxelState::kUnknown);
}

}  // namespace
}  // namespace gs::mapping
