#include "gs/protocol/scenario.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace gs::protocol {
namespace {

const char* kFull = R"(
name: demo
scene: {mesh: plant.ply, scale: 2.0, up: y, translation: [1, 2, 3]}
bounds: {min: [-40, -30, 0], max: [40, 30, 20]}
map: {voxel: 0.15, w_th: 0.3, truncation_voxels: 5, integration: projective}
camera: {width: 640, height: 480, fx: 300, fy: 310, range: [1.0, 5.0], fov: [90, 60],
         e_d: 0.2, baseline: 0.12, noise: false, smoothing: false}
uav: {speed: 0.7, collision_radius: 0.8, sensing_time: 2.0, yaw_rate: 30, unknown_clearance: 0.3}
planner: {delta_pose: 3.6, d_v: 2.5, d_v_max: 5.0, lambda_tc: 0.17, lambda_ic: 0.15,
          replan_fraction: 0.4, algorithm: nnb, horizon_clusters: 0, max_visits_per_ise: 3,
          fleet_allocation: false, first_cluster: tour, frontier_shift: 0.4,
          min_member_ises: 4}
uavs: [{start: [0, -25, 2, 90]}, {start: [2, -25, 2, 45]}]
timeout: 900
)";

TEST(Scenario, ParsesEveryKey) {
  auto r = parseScenario(kFull, "/data");
  ASSERT_TRUE(r.ok()) << r.error().message();
  const Scenario& s = *r;
  EXPECT_EQ(s.name, "demo");
  EXPECT_EQ(s.scene.mesh, "plant.ply");
  EXPECT_DOUBLE_EQ(s.scene.scale, 2.0);
  EXPECT_EQ(s.scene.up, 'y');
  EXPECT_EQ(s.scene.translation, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(s.bounds.min, Eigen::Vector3d(-40, -30, 0));
  EXPECT_EQ(s.bounds.max, Eigen::Vector3d(40, 30, 20));
  EXPECT_DOUBLE_EQ(s.map.voxel, 0.15);
  EXPECT_EQ(s.map.truncation_voxels, 5);
  EXPECT_EQ(s.map.integration, "projective");
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_DOUBLE_EQ(s.camera.fy, 310);
  EXPECT_DOUBLE_EQ(s.camera.min_range, 1.0);
  EXPECT_DOUBLE_EQ(s.camera.max_range, 5.0);
  EXPECT_FALSE(s.camera.noise);
  EXPECT_DOUBLE_EQ(s.cxOrCentre(), 319.5);
  EXPECT_DOUBLE_EQ(s.uav.speed, 0.7);
  EXPECT_DOUBLE_EQ(s.uav.yaw_rate_deg, 30);
  EXPECT_DOUBLE_EQ(s.uav.unknownClearance(), 0.3);
  EXPECT_DOUBLE_EQ(s.planner.lambda_tc, 0.17);
  EXPECT_DOUBLE_EQ(s.planner.replan_fraction, 0.4);
  EXPECT_EQ(s.planner.algorithm, "nnb");
  EXPECT_EQ(s.planner.horizon_clusters, 0);
  EXPECT_EQ(s.planner.max_visits_per_ise, 3);
  EXPECT_FALSE(s.planner.fleet_allocation);
  EXPECT_EQ(s.planner.first_cluster, "tour");
  EXPECT_DOUBLE_EQ(s.planner.frontier_shift, 0.4);
  EXPECT_EQ(s.planner.min_member_ises, 4);
  ASSERT_EQ(s.uavs.size(), 2u);
  EXPECT_DOUBLE_EQ(s.uavs[1].yaw_deg, 45);
  EXPECT_DOUBLE_EQ(s.timeout_s, 900);
  EXPECT_EQ(s.file_dir, std::filesystem::path("/data"));
}

TEST(Scenario, DefaultsAreTableOneScenarioOne) {
  auto r = parseScenario("scene: {builtin: box}\nbounds: {min: [0,0,0], max: [1,1,1]}\n");
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_DOUBLE_EQ(r->map.voxel, 0.3);
  EXPECT_DOUBLE_EQ(r->map.w_th, 0.3);
  EXPECT_EQ(r->map.integration, "ray");
  EXPECT_DOUBLE_EQ(r->camera.fx, 376);
  EXPECT_EQ(r->camera.width, 752);
  EXPECT_DOUBLE_EQ(r->camera.max_range, 8.0);
  EXPECT_DOUBLE_EQ(r->planner.delta_pose, 4.7);
  EXPECT_TRUE(r->planner.fleet_allocation);
  EXPECT_FALSE(r->uav.unknown_clearance.has_value());
  EXPECT_DOUBLE_EQ(r->uav.unknownClearance(), r->uav.collision_radius);
  EXPECT_EQ(r->planner.first_cluster, "best");
  EXPECT_DOUBLE_EQ(r->planner.frontier_shift, 0.0);
  EXPECT_EQ(r->planner.min_member_ises, 1);
  EXPECT_DOUBLE_EQ(r->uav.speed, 0.5);
}

struct BadCase {
  const char* yaml;
  const char* field;
};

class ScenarioRejects : public ::testing::TestWithParam<BadCase> {};

TEST_P(ScenarioRejects, NamesTheField) {
  auto r = parseScenario(GetParam().yaml);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, GetParam().field) << r.error().message();
  EXPECT_FALSE(r.error().reason.empty());
}

#define BASE "scene: {builtin: box}\nbounds: {min: [0,0,0], max: [10,10,10]}\n"
INSTANTIATE_TEST_SUITE_P(
    BadInput, ScenarioRejects,
    ::testing::Values(
        BadCase{BASE "mapp: {voxel: 0.3}\n", "mapp"},
        BadCase{BASE "map: {voxl: 0.3}\n", "map.voxl"},
        BadCase{BASE "map: {voxel: -1}\n", "map.voxel"},
        BadCase{BASE "map: {voxel: abc}\n", "map.voxel"},
        BadCase{BASE "map: {voxel: .nan}\n", "map.voxel"},
        BadCase{BASE "map: {truncation_voxels: 2.5}\n", "map.truncation_voxels"},
        BadCase{BASE "map: {integration: octree}\n", "map.integration"},
        BadCase{BASE "camera: {range: [5, 1]}\n", "camera.range"},
        BadCase{BASE "camera: {range: [1, 200]}\n", "camera.range"},
        BadCase{BASE "camera: {range: [1]}\n", "camera.range"},
        BadCase{BASE "camera: {width: 5000}\n", "camera.width"},
        BadCase{BASE "camera: {cx: 900}\n", "camera.cx"},
        BadCase{BASE "camera: {noise: maybe}\n", "camera.noise"},
        BadCase{BASE "uav: {speed: 0}\n", "uav.speed"},
        BadCase{BASE "uav: {unknown_clearance: -0.1}\n", "uav.unknown_clearance"},
        BadCase{BASE "uav: {unknown_clearance: 1.5}\n", "uav.unknown_clearance"},
        BadCase{BASE "uav: {unknown_clearance: .nan}\n", "uav.unknown_clearance"},
        BadCase{BASE "planner: {d_v: 3, d_v_max: 2}\n", "planner.d_v_max"},
        BadCase{BASE "planner: {replan_fraction: 1.5}\n", "planner.replan_fraction"},
        BadCase{BASE "planner: {algorithm: greedy}\n", "planner.algorithm"},
        BadCase{BASE "planner: {horizon_clusters: -1}\n", "planner.horizon_clusters"},
        BadCase{BASE "planner: {first_cluster: nearest}\n", "planner.first_cluster"},
        BadCase{BASE "planner: {frontier_shift: 1.0}\n", "planner.frontier_shift"},
        BadCase{BASE "planner: {frontier_shift: -0.1}\n", "planner.frontier_shift"},
        BadCase{BASE "planner: {frontier_shift: .nan}\n", "planner.frontier_shift"},
        BadCase{BASE "planner: {min_member_ises: 0}\n", "planner.min_member_ises"},
        BadCase{BASE "planner: {max_visits_per_ise: 0}\n", "planner.max_visits_per_ise"},
        BadCase{BASE "uavs: [{start: [0, 0, 2]}]\n", "uavs[0].start"},
        BadCase{BASE "uavs: [{start: [50, 0, 2, 0]}]\n", "uavs[0].start"},
        BadCase{BASE "uavs: [{begin: [0, 0, 2, 0]}]\n", "uavs[0].begin"},
        BadCase{"scene: {builtin: box, mesh: a.ply}\nbounds: {min: [0,0,0], max: [1,1,1]}\n",
                "scene"},
        BadCase{"scene: {builtin: box}\nbounds: {min: [0,0,0], max: [1,0,1]}\n", "bounds"},
        BadCase{"scene: {builtin: box, up: w}\nbounds: {min: [0,0,0], max: [1,1,1]}\n", "scene.up"},
        BadCase{"bounds: {min: [0,0,0], max: [1,1,1]}\n", "scene"},
        BadCase{"scene: {builtin: box}\n", "bounds"}, BadCase{"[1, 2, 3]\n", ""},
        BadCase{"scene: {builtin: box\n", ""}));
#undef BASE

TEST(Scenario, ResolvesMeshAgainstSceneDirThenFileDir) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("gs_scn_" + std::to_string(::getpid()));
  fs::create_directories(dir / "scenes");
  fs::create_directories(dir / "scenario");
  std::ofstream(dir / "scenes" / "m.ply") << "ply\n";
  std::ofstream(dir / "scenario" / "local.ply") << "ply\n";
  std::ofstream(dir / "scenario" / "s.yaml")
      << "scene: {mesh: m.ply}\nbounds: {min: [0,0,0], max: [1,1,1]}\n";

  ::unsetenv("GS_SCENE_DIR");
  auto s = loadScenario(dir / "scenario" / "s.yaml");
  ASSERT_TRUE(s.ok()) << s.error().message();
  EXPECT_EQ(s->name, "s");
  auto missing = resolveMeshPath(*s);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().field, "scene.mesh");

  auto found = resolveMeshPath(*s, dir / "scenes");
  ASSERT_TRUE(found.ok()) << found.error().message();
  EXPECT_EQ(*found, dir / "scenes" / "m.ply");

  s.value().scene.mesh = "local.ply";
  auto local = resolveMeshPath(*s, dir / "scenes");
  ASSERT_TRUE(local.ok()) << local.error().message();
  EXPECT_EQ(*local, dir / "scenario" / "local.ply");
  fs::remove_all(dir);
}

TEST(Scenario, MissingFileIsAClearError) {
  auto r = loadScenario("/nonexistent/scenario.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().reason.find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace gs::protocol
