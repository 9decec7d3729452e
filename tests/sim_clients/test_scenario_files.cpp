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

// `starts_apart`: the starts are as far apart as every plan must keep the UAVs.
void checkScenario(const std::string& file, bool needs_scene_dir, bool starts_apart = true) {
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
  // The starts are as far apart as every plan must keep the UAVs (issue 20): a fleet that
  // starts closer is held to the bare 2 x radius floor until it spreads out, with no margin.
  if (!starts_apart) return;
  const double apart = s->uav.minSeparation();
  for (std::size_t a = 0; a < s->uavs.size(); ++a)
    for (std::size_t b = a + 1; b < s->uavs.size(); ++b)
      EXPECT_GE((s->uavs[a].position - s->uavs[b].position).norm(), apart - 1e-9)
          << file << ": starts " << a << " and " << b;
}

}  // namespace

// The experiment grid's scenarios start the fleet at least the separation apart. The demo and
// test scenarios (and the south start that reproduces issue 20) still start UAVs 1-2 m apart:
// they are held to the 2 x radius floor until they spread out (open in issue 20).
TEST(ScenarioFiles, S1Builtin) { checkScenario("S1_builtin.yaml", false, false); }
TEST(ScenarioFiles, S2Builtin) { checkScenario("S2_builtin.yaml", false, false); }
TEST(ScenarioFiles, BoxSmall) { checkScenario("box_small.yaml", false, false); }
TEST(ScenarioFiles, BoxSmallWide) { checkScenario("box_small_wide.yaml", false, false); }
TEST(ScenarioFiles, CourtyardSmall) { checkScenario("courtyard_small.yaml", false, false); }
TEST(ScenarioFiles, S1Powerplant) { checkScenario("S1_powerplant.yaml", true); }
TEST(ScenarioFiles, S2Liberty) { checkScenario("S2_liberty.yaml", true); }
TEST(ScenarioFiles, S1PowerplantSouth) { checkScenario("S1_powerplant_south.yaml", true, false); }
TEST(ScenarioFiles, S1PowerplantX2) { checkScenario("S1_powerplant_x2.yaml", true); }
TEST(ScenarioFiles, S1PowerplantSouthTsdfOnly) {
  checkScenario("S1_powerplant_south_tsdf_only.yaml", true, false);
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
