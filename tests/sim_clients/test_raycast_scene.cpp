// Embree scene: single rays, packets agree with single rays, occlusion and closest points.
#include <gtest/gtest.h>

#include <random>

#include "gs/sim/mesh_primitives.h"
#include "gs/sim/raycast_scene.h"

using gs::sim::Ray;
using gs::sim::RaycastScene;

namespace {
RaycastScene unitCube() {
  auto s = RaycastScene::build(gs::sim::makeBox({-1, -1, -1}, {1, 1, 1}));
  EXPECT_TRUE(s);
  return std::move(s).value();
}
}  // namespace

TEST(RaycastScene, SingleRayHitsBoxFace) {
  const RaycastScene scene = unitCube();
  Ray r;
  r.origin = {-5, 0.2f, 0.3f};
  r.direction = {2, 0, 0};  // not unit: t is in units of |direction|
  const auto hit = scene.intersect(r);
  ASSERT_TRUE(hit.hit());
  EXPECT_NEAR(hit.t, 2.f, 1e-5);
  EXPECT_TRUE(hit.normal.isApprox(Eigen::Vector3f(-1, 0, 0), 1e-5f));
  r.t_far = 1.9f;
  EXPECT_FALSE(scene.intersect(r).hit());
  EXPECT_FALSE(scene.occluded(r));
  r.t_far = 2.1f;
  EXPECT_TRUE(scene.occluded(r));
}

TEST(RaycastScene, PacketsMatchSingleRays) {
  const RaycastScene scene = unitCube();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.5f, 1.5f);
  std::vector<Ray> rays(101);  // not a multiple of 16 on purpose
  for (auto& r : rays) {
    r.origin = {-4, u(rng), u(rng)};
    r.direction = Eigen::Vector3f(1, u(rng) * 0.1f, u(rng) * 0.1f);
  }
  std::vector<gs::sim::RayHit> hits(rays.size());
  scene.intersect(rays, hits, false);
  int n_hit = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const auto single = scene.intersect(rays[i]);
    ASSERT_EQ(single.hit(), hits[i].hit()) << i;
    if (single.hit()) {
      ++n_hit;
      EXPECT_NEAR(single.t, hits[i].t, 1e-5);
      EXPECT_EQ(single.triangle, hits[i].triangle);
    }
  }
  EXPECT_GT(n_hit, 20);
  EXPECT_LT(n_hit, 101);
}

TEST(RaycastScene, ClosestPoint) {
  const RaycastScene scene = unitCube();
  auto c = scene.closestPoint({3, 0, 0});
  ASSERT_TRUE(c.found());
  EXPECT_NEAR(c.distance, 2.f, 1e-5);
  EXPECT_TRUE(c.point.isApprox(Eigen::Vector3f(1, 0, 0), 1e-5f));
  c = scene.closestPoint({2, 2, 1});  // nearest is the edge x = y = 1
  EXPECT_NEAR(c.distance, std::sqrt(2.f), 1e-5);
  EXPECT_FALSE(scene.closestPoint({3, 0, 0}, 1.5f).found());
  c = scene.closestPoint({0, 0, 0.5f});  // inside: nearest face z = 1
  EXPECT_NEAR(c.distance, 0.5f, 1e-5);
}

TEST(RaycastScene, EmptyMeshIsAnError) {
  auto s = RaycastScene::build(gs::sim::TriangleMesh{});
  ASSERT_FALSE(s);
  gs::sim::TriangleMesh bad;
  bad.vertices = {{0, 0, 0}};
  bad.faces = {{0, 1, 2}};
  EXPECT_FALSE(RaycastScene::build(bad));
}
