#include "gs/planner/map_view.h"

#include <gtest/gtest.h>

#include "planner_test_layers.h"

namespace gs::planner {
namespace {

using test::box;
using test::makeWorld;

// Known free space x, y in [-4, 4], z in [0, 6]; a wall (occupied) beyond x = 3; unknown outside.
test::TestWorld wallWorld() {
  return makeWorld(
      0.2, box({-10, -10, 0}, {10, 10, 10}), {-20, -20, 0}, {20, 20, 30},
      [](const Eigen::Vector3d& p) {
        return p.x() > 3.0 ? mapping::VoxelState::kOccupied : mapping::VoxelState::kEmpty;
      },
      1.0, 0.1);
}

LayerMapView viewWith(const test::TestWorld& w, const mapping::CollisionMap* surface,
                      double unknown_clearance) {
  LayerMapView::Config c = w.view->config();
  c.unknown_clearance = unknown_clearance;
  return LayerMapView(w.layer.get(), w.collision.get(), c, surface);
}

TEST(LayerMapView, UnknownSpaceMayKeepLessClearanceThanSurface) {
  const test::TestWorld w = wallWorld();
  mapping::CollisionMap::Config sc;
  sc.unknown_is_obstacle = false;
  mapping::CollisionMap surface(w.layer.get(), sc);
  surface.recomputeAll();

  const Eigen::Vector3d below_unknown(0, 0, 5.5);  // 0.5 m under unknown space, far from the wall
  const Eigen::Vector3d near_wall(2.5, 0, 3);      // 0.5 m from the wall
  const Eigen::Vector3d in_unknown(0, 0, 6.5);

  // Cautious (the default): unknown keeps the collision radius.
  EXPECT_FALSE(w.view->isPoseFree(below_unknown));
  EXPECT_TRUE(w.view->isPoseFree({0, 0, 3}));
  // 0.3 m from unknown, 1 m from surface.
  const LayerMapView near = viewWith(w, &surface, 0.3);
  EXPECT_TRUE(near.isPoseFree(below_unknown));
  EXPECT_FALSE(near.isPoseFree(near_wall));
  EXPECT_FALSE(near.isPoseFree(in_unknown));
  EXPECT_FALSE(viewWith(w, &surface, 0.6).isPoseFree(below_unknown));
  // 0: unknown is free, the wall still keeps its metre.
  const LayerMapView optimistic = viewWith(w, &surface, 0.0);
  EXPECT_TRUE(optimistic.isPoseFree(in_unknown));
  EXPECT_TRUE(optimistic.isPoseFree({0, 0, 9.5}));
  EXPECT_FALSE(optimistic.isPoseFree(near_wall));
  EXPECT_FALSE(optimistic.isPoseFree({3.5, 0, 3}));  // inside the wall
  EXPECT_FALSE(optimistic.isPoseFree({0, 0, 12}));   // out of bounds
  // Without the surface-only map the view stays cautious whatever the setting.
  EXPECT_FALSE(viewWith(w, nullptr, 0.0).isPoseFree(below_unknown));
}

// Near a UAV (the roadmap's exempt ball) unknown space does not count, but seen surface does:
// occupied voxels, and hit evidence when the view has it.
TEST(LayerMapView, SeenSurfaceIsHeldAgainstPointsNearAUav) {
  const test::TestWorld w = wallWorld();
  const Eigen::Vector3d near_wall(2.5, 0.1, 3.1);  // a voxel centre; the wall's from x = 3.1
  EXPECT_NEAR(w.view->seenSurfaceDistance(near_wall, 2.0), 0.6, 1e-9);
  EXPECT_TRUE(w.view->isClearOfSeenSurface(near_wall, 0.55));
  EXPECT_FALSE(w.view->isClearOfSeenSurface(near_wall, 1.0));
  // Unknown space just above the known box is not seen surface.
  EXPECT_TRUE(w.view->isClearOfSeenSurface({0, 0, 9.8}, 1.0));
  EXPECT_FALSE(w.view->isPoseFree({0, 0, 9.8}));
  EXPECT_EQ(w.view->seenSurfaceDistance({-2, 0, 3}, 1.0), 1.0);  // nothing within the cap
  // A hit-evidence obstacle in known empty space counts too.
  mapping::HitLayer hits(w.layer.get());
  std::vector<float> depth(16 * 12, 2.0f);
  mapping::DepthFrame f;
  f.width = 16;
  f.height = 12;
  f.depth_m = depth;
  f.intrinsics = {8.0, 8.0, 8.0, 6.0, 0.5, 8.0};
  f.T_W_C = Eigen::Isometry3d::Identity();  // looking along +z: returns at z = 2, near x = y = 0
  f.T_W_C.translation() = Eigen::Vector3d(0, 0, 1);
  hits.integrate(f, {});
  ASSERT_TRUE(hits.isObstacle(w.layer->voxelIndexOf({0.01, 0.01, 3.0})));
  const LayerMapView with_hits(w.layer.get(), w.collision.get(), w.view->config(), nullptr, &hits);
  EXPECT_FALSE(with_hits.isClearOfSeenSurface({0, 0, 3.5}, 1.0));
  EXPECT_TRUE(w.view->isClearOfSeenSurface({0, 0, 3.5}, 1.0));
}

}  // namespace
}  // namespace gs::planner
