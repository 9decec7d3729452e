// Volumetric frontiers (exploration/frontiers.h): where a fleet that has seen no surface goes.
#include "gs/planner/exploration/frontiers.h"

#include <gtest/gtest.h>

#include <cmath>

#include "planner_test_layers.h"

namespace gs::planner {
namespace {

using mapping::VoxelState;
using test::box;
using test::makeWorld;

// Bounds 12 x 12 x 6 m at 0.3 m voxels; known empty for x < known_x, unknown beyond.
test::TestWorld halfKnown(
    double known_x, const std::function<bool(const Eigen::Vector3d&)>& occupied =
                        [](const Eigen::Vector3d&) { return false; }) {
  return makeWorld(0.3, box({0, 0, 0}, {12, 12, 6}), {0, 0, 0}, {40, 40, 20},
                   [&](const Eigen::Vector3d& c) {
                     if (c.x() >= known_x) return VoxelState::kUnknown;
                     return occupied(c) ? VoxelState::kOccupied : VoxelState::kEmpty;
                   });
}

TEST(Frontiers, TargetsLookIntoTheUnknownFromFreePosesOnTheKnownSide) {
  const auto w = halfKnown(6.0);
  const auto targets = frontierTargets(*w.layer, *w.view, 1.0);
  ASSERT_FALSE(targets.empty());
  for (const auto& t : targets) {
    EXPECT_TRUE(w.view->isPoseFree(t.pose.position_W)) << t.pose.position_W.transpose();
    EXPECT_LT(t.pose.position_W.x(), 6.0 - 1.0);        // clear of the unknown by the radius
    EXPECT_GT(t.pose.position_W.x(), 6.0 - 4.0 - 1.0);  // within the standoff limit
    EXPECT_NEAR(t.pose.yaw, 0.0, 1e-9);                 // facing +x, the unknown
    EXPECT_GE(t.voxels, 3u);
  }
  // Deterministic and sorted by cell.
  const auto again = frontierTargets(*w.layer, *w.view, 1.0);
  ASSERT_EQ(again.size(), targets.size());
  for (size_t i = 0; i < targets.size(); ++i) {
    EXPECT_EQ(again[i].cell, targets[i].cell);
    EXPECT_EQ(again[i].pose.position_W, targets[i].pose.position_W);
    if (i > 0) {
      EXPECT_TRUE(mapping::Index3Less()(targets[i - 1].cell, targets[i].cell));
    }
  }
}

TEST(Frontiers, UnknownOutsideTheBoundsIsNoFrontier) {
  // Everything inside the bounds known: the unknown beyond them is not the fleet's to see.
  const auto w = halfKnown(100.0);
  EXPECT_TRUE(frontierTargets(*w.layer, *w.view, 1.0).empty());
}

TEST(Frontiers, AFrontierWithNoFreePoseGivesNoTarget) {
  // Only a 1.2 m slab is known: no sphere of radius 1 m fits in known free space.
  const auto w = halfKnown(1.2);
  EXPECT_TRUE(frontierTargets(*w.layer, *w.view, 1.0).empty());
}

TEST(Frontiers, SurfaceSeenTellsAnEmptyMapFromOneWithASurface) {
  const auto empty = halfKnown(6.0);
  EXPECT_FALSE(surfaceSeen(*empty.layer));
  const auto with_wall = halfKnown(6.0, [](const Eigen::Vector3d& c) { return c.x() > 5.5; });
  EXPECT_TRUE(surfaceSeen(*with_wall.layer));
}

}  // namespace
}  // namespace gs::planner
