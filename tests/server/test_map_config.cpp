#include "gs/server/map_config.h"

#include <gtest/gtest.h>

namespace gs::server {
namespace {

protocol::Scenario statueLike() {
  protocol::Scenario s;
  s.map.voxel = 0.15;
  s.map.w_th = 0.4;
  s.map.truncation_voxels = 5;
  s.map.max_weight = 500.0;
  s.bounds.min = Eigen::Vector3d(-15, -17, 0);
  s.bounds.max = Eigen::Vector3d(15, 17, 65);
  s.camera.min_range = 1.0;
  s.camera.max_range = 5.0;
  s.uav.collision_radius = 1.5;
  return s;
}

TEST(MapConfig, CarriesTheScenariosMapCameraAndClearance) {
  const auto c = mapperConfig(statueLike(), 3);
  EXPECT_DOUBLE_EQ(c.layer.voxel_size, 0.15);
  EXPECT_EQ(c.layer.truncation_voxels, 5);
  EXPECT_FLOAT_EQ(c.layer.w_th, 0.4f);
  EXPECT_FLOAT_EQ(c.layer.max_weight, 500.0f);
  EXPECT_EQ(c.layer.bounds.min, Eigen::Vector3d(-15, -17, 0));
  EXPECT_EQ(c.layer.bounds.max, Eigen::Vector3d(15, 17, 65));
  // Rays stop at the camera's range; the mesh shows only known surface.
  EXPECT_DOUBLE_EQ(c.integrator.max_ray_length, 5.0);
  EXPECT_FLOAT_EQ(c.mesh.min_corner_weight, 0.4f);
  EXPECT_FALSE(c.integrator.projective);
  EXPECT_EQ(c.integrator.num_threads, 3);
  // Clearance is answered beyond the collision radius (plus two voxels and a margin).
  EXPECT_GE(c.collision.max_distance, 1.5 + 2 * 0.15);
  EXPECT_TRUE(c.collision.unknown_is_obstacle);  // cautious navigation by default
  EXPECT_FALSE(c.surface_collision);
}

TEST(MapConfig, ProjectiveIntegrationOptimisticNavigationAndAtLeastOneThread) {
  auto s = statueLike();
  s.map.integration = "projective";
  const auto c = mapperConfig(s, 0);
  EXPECT_TRUE(c.integrator.projective);
  EXPECT_EQ(c.integrator.num_threads, 1);
  s.uav.unknown_clearance = 0.5;  // less than from surface: keep the surface's clearance too
  EXPECT_TRUE(mapperConfig(s, 1).surface_collision);
}

}  // namespace
}  // namespace gs::server
