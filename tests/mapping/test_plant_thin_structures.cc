// Regression on the real power plant (issue 20): around the ~0.2 m post near
// (-24.5, 17.9, 5.1) that a UAV flew through at 0.3 m voxels, with the simulator's camera and
// stereo noise and gsd's map configuration, no segment that cuts the ground-truth mesh may be
// free in the collision maps. Skips without ../shared/scenes (GS_SCENE_DIR).
#include "gs/mapping/mapper.h"
#include "gs/protocol/scenario.h"
#include "gs/server/map_config.h"
#include "gs/sim/depth_camera.h"
#include "gs/sim/frames.h"
#include "gs/sim/raycast_scene.h"
#include "gs/sim/scenes.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <random>

namespace gs {
namespace {

namespace fs = std::filesystem;

struct Counts {
  int crossing = 0;  // sampled segments that cut the ground truth
  int free = 0;      // ... that the collision map nevertheless calls free
};

class PlantThinStructures : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* dir = std::getenv("GS_SCENE_DIR");
    if (dir == nullptr || !fs::exists(fs::path(dir) / "powerplant_65m.ply")) {
      GTEST_SKIP() << "GS_SCENE_DIR lacks powerplant_65m.ply (../shared/scenes); skipping";
    }
    auto s = protocol::loadScenario(fs::path(GS_TEST_SOURCE_DIR) / "sim_clients" / "scenarios" /
                                    "S1_powerplant.yaml");
    ASSERT_TRUE(s) << s.error().message();
    scenario_ = *s;
    auto mesh = sim::loadScene(scenario_);
    ASSERT_TRUE(mesh) << mesh.error().message();
    auto scene = sim::RaycastScene::build(*mesh);
    ASSERT_TRUE(scene) << scene.error().message();
    scene_ = std::make_unique<sim::RaycastScene>(std::move(*scene));
  }

  double clearance(const Eigen::Vector3d& p) const {
    return scene_->closestPoint(p.cast<float>(), 5.0f).distance;
  }

  // Views of the post from all around it, 4 m away at three heights, where a UAV could be.
  void mapAroundPost(mapping::Mapper* mapper) const {
    const sim::DepthCamera camera(sim::depthCameraConfig(scenario_));
    std::uint64_t seed = 1;
    for (double z : {3.0, 5.0, 7.0})
      for (int i = 0; i < 16; ++i) {
        const double a = 2.0 * std::numbers::pi * i / 16;
        const Eigen::Vector3d eye = post_ + Eigen::Vector3d(4 * std::cos(a), 4 * std::sin(a), 0);
        if (!(clearance(Eigen::Vector3d(eye.x(), eye.y(), z)) > 1.0)) continue;
        const sim::UavPose pose{{eye.x(), eye.y(), z}, a + std::numbers::pi};
        const Eigen::Isometry3d T = sim::T_W_C(pose);
        const sim::DepthImage img = camera.render(*scene_, T, seed++);
        mapping::DepthFrame f;
        f.width = img.width;
        f.height = img.height;
        f.depth_m = img.depth;
        const auto& c = camera.config();
        f.intrinsics = {c.fx, c.fy, c.cx, c.cy, c.min_range, c.max_range};
        f.T_W_C = T;
        ASSERT_TRUE(mapper->integrate(f).ok());
      }
  }

  // Random 2 m segments within 3 m of the post with both ends 0.3 m from the ground truth.
  Counts crossings(const mapping::CollisionMap& map) const {
    Counts c;
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 20000; ++i) {
      const Eigen::Vector3d a = post_ + 3.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      const Eigen::Vector3d dir = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Vector3d b = a + 2.0 * dir;
      if (!(clearance(a) > 0.3) || !(clearance(b) > 0.3)) continue;
      sim::Ray ray;
      ray.origin = a.cast<float>();
      ray.direction = (b - a).cast<float>();
      ray.t_far = 1.0f;
      if (!scene_->occluded(ray)) continue;
      ++c.crossing;
      c.free += map.isSegmentFree(a, b, 0.05) ? 1 : 0;
    }
    return c;
  }

  protocol::Scenario scenario_;
  std::unique_ptr<sim::RaycastScene> scene_;
  const Eigen::Vector3d post_{-24.5, 17.9, 5.1};
};

TEST_F(PlantThinStructures, NoSegmentThroughTheGroundTruthIsFree) {
  mapping::Mapper::Config config = server::mapperConfig(scenario_, 2);
  config.surface_collision = true;  // also the map of the smaller unknown clearance
  config.update_mesh = false;
  mapping::Mapper with_hits(config);
  mapAroundPost(&with_hits);
  const Counts cautious = crossings(with_hits.collision());
  const Counts surface = crossings(*with_hits.surfaceCollision());
  ASSERT_GT(cautious.crossing, 200);
  EXPECT_EQ(cautious.free, 0) << "of " << cautious.crossing << " crossing segments";
  EXPECT_EQ(surface.free, 0) << "of " << surface.crossing << " crossing segments";

  config.hit_obstacles = false;  // what the TSDF alone gave (printed, for the record)
  mapping::Mapper tsdf_only(config);
  mapAroundPost(&tsdf_only);
  const Counts before = crossings(*tsdf_only.surfaceCollision());
  std::printf("crossing segments free: TSDF only %d / %d, with hit evidence %d / %d\n", before.free,
              before.crossing, surface.free, surface.crossing);
}

}  // namespace
}  // namespace gs
