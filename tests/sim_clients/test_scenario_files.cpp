// Every scenario file in sim_clients/scenarios parses, its scene loads, the structures lie
// inside the bounds, and every UAV start is collision-free.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "gs/protocol/scenario.h"
#include "gs/sim/raycast_scene.h"
#include "gs/sim/scenes.h"

namespace fs = std::filesystem;

namespace {

fs::path scenarioDir() {
  const char* src = std::getenv("GS_SOURCE_DIR");
  return fs::path(src != nullptr ? src : GS_TEST_SOURCE_DIR) / "sim_clients" / "scenarios";
}

void checkScenario(const std::string& file, bool needs_scene_dir) {
  const char* scene_dir = std::getenv("GS_SCENE_DIR");
  if (needs_scene_dir &&
      (scene_dir == nullptr || !fs::exists(fs::path(scene_dir) / "powerplant_65m.ply"))) {
    GTEST_SKIP() << "GS_SCENE_DIR lacks the real scenes; skipping " << file;
  }
  auto s = gs::protocol::loadScenario(scenarioDir() / file);
  ASSERT_TRUE(s) << file << ": " << s.error().message();
  auto mesh = gs::sim::loadScene(*s);
  ASSERT_TRUE(mesh) << file << ": " << mesh.error().message();
  // Structures (not the ground plane, which may extend further) inside the bounds.
  Eigen::AlignedBox3f structures;
  for (const auto& f : mesh->faces) {
    for (int k = 0; k < 3; ++k) {
      if (mesh->vertices[f[k]].z() > 0.05f) structures.extend(mesh->vertices[f[k]]);
    }
  }
  const Eigen::AlignedBox3f bounds(s->bounds.min.cast<float>(), s->bounds.max.cast<float>());
  EXPECT_TRUE(bounds.contains(structures)) << file;
  auto scene = gs::sim::RaycastScene::build(*mesh);
  ASSERT_TRUE(scene);
  ASSERT_GE(s->uavs.size(), 2u) << file;
  for (const auto& u : s->uavs) {
    const auto c = scene->closestPoint(u.position.cast<float>());
    EXPECT_GT(c.distance, s->uav.collision_radius) << file << " start " << u.position.transpose();
  }
}

}  // namespace

TEST(ScenarioFiles, S1Builtin) { checkScenario("S1_builtin.yaml", false); }
TEST(ScenarioFiles, S2Builtin) { checkScenario("S2_builtin.yaml", false); }
TEST(ScenarioFiles, BoxSmall) { checkScenario("box_small.yaml", false); }
TEST(ScenarioFiles, CourtyardSmall) { checkScenario("courtyard_small.yaml", false); }
TEST(ScenarioFiles, S1Powerplant) { checkScenario("S1_powerplant.yaml", true); }
TEST(ScenarioFiles, S2Liberty) { checkScenario("S2_liberty.yaml", true); }
TEST(ScenarioFiles, S1PowerplantSouth) { checkScenario("S1_powerplant_south.yaml", true); }
TEST(ScenarioFiles, S1PowerplantX2) { checkScenario("S1_powerplant_x2.yaml", true); }
TEST(ScenarioFiles, S1PowerplantSouthTsdfOnly) {
  checkScenario("S1_powerplant_south_tsdf_only.yaml", true);
}

TEST(ScenarioFiles, TableOneParameters) {
  auto s1 = gs::protocol::loadScenario(scenarioDir() / "S1_builtin.yaml");
  auto s2 = gs::protocol::loadScenario(scenarioDir() / "S2_liberty.yaml");
  ASSERT_TRUE(s1);
  ASSERT_TRUE(s2);
  EXPECT_DOUBLE_EQ(s1->map.voxel, 0.3);
  EXPECT_DOUBLE_EQ(s1->planner.lambda_tc, 0.3);
  EXPECT_DOUBLE_EQ(s1->planner.lambda_ic, 0.03);
  EXPECT_DOUBLE_EQ(s2->map.voxel, 0.15);
  EXPECT_DOUBLE_EQ(s2->camera.min_range, 1.0);
  EXPECT_DOUBLE_EQ(s2->camera.max_range, 5.0);
  EXPECT_DOUBLE_EQ(s2->planner.delta_pose, 3.6);
  EXPECT_DOUBLE_EQ(s2->planner.lambda_tc, 0.17);
  EXPECT_EQ(s1->uavs.size(), 5u);
}
