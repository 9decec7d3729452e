// Randomized start sets: the same K gives the same poses, different K differ, and every pose
// keeps the constraints (bounds, clearance, camera range and yaw, outside, separation).
#include "gs/experiments/start_sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>

#include "gs/sim/mesh_primitives.h"
#include "gs/sim/scenes.h"

namespace gs::experiments {
namespace {

namespace fs = std::filesystem;
using protocol::UavStartSpec;
using sim::ClosestPoint;
using sim::loadScene;
using sim::makeBox;
using sim::makeGroundPlane;
using sim::Ray;
using sim::RaycastScene;
using sim::TriangleMesh;

fs::path scenarioDir() {
  const char* src = std::getenv("GS_SOURCE_DIR");
  return fs::path(src != nullptr ? src : GS_TEST_SOURCE_DIR) / "sim_clients" / "scenarios";
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Fixture {
  protocol::Scenario scenario;
  TriangleMesh mesh;
};

Fixture load(const std::string& file) {
  auto s = protocol::loadScenario(scenarioDir() / file);
  EXPECT_TRUE(s) << s.error().message();
  auto mesh = loadScene(*s);
  EXPECT_TRUE(mesh) << mesh.error().message();
  return {*s, *mesh};
}

void expectSame(const std::vector<UavStartSpec>& a, const std::vector<UavStartSpec>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].position, b[i].position) << i;
    EXPECT_EQ(a[i].yaw_deg, b[i].yaw_deg) << i;
  }
}

TEST(StartSampler, SameSetSamePosesAndPrefixStable) {
  const Fixture f = load("box_small.yaml");
  auto a = StartSampler::build(f.mesh, startSetConfigFor(f.scenario));
  auto b = StartSampler::build(f.mesh, startSetConfigFor(f.scenario));
  ASSERT_TRUE(a) << a.error().message();
  ASSERT_TRUE(b) << b.error().message();
  const auto first = a->draw(3, 3), again = b->draw(3, 3), four = a->draw(3, 4);
  ASSERT_TRUE(first) << first.error().message();
  ASSERT_TRUE(again && four);
  expectSame(*first, *again);
  // The first n poses do not depend on how many more are drawn.
  expectSame(*first, std::vector<UavStartSpec>(four->begin(), four->begin() + 3));
  // Rounded to 1 mm and 0.01 degree, so that the YAML written from them is exactly them.
  for (const auto& s : *first) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(s.position[k], std::round(s.position[k] * 1000) / 1000);
    EXPECT_EQ(s.yaw_deg, std::round(s.yaw_deg * 100) / 100);
  }
}

// The poses depend on K alone (std::mt19937_64 and our own uniform mapping): these are the
// values on every machine, and a change of the sampler shows here.
TEST(StartSampler, KnownPosesOfStartSetOneOnTheBox) {
  const Fixture f = load("box_small.yaml");
  auto sampler = StartSampler::build(f.mesh, startSetConfigFor(f.scenario));
  ASSERT_TRUE(sampler) << sampler.error().message();
  const auto set = sampler->draw(1, 3);
  ASSERT_TRUE(set) << set.error().message();
  // Each 1.5 x 0.5 m or more off the box and the ground, facing the box's nearest point.
  const std::vector<UavStartSpec> expected = {{{0.719, -5.058, 1.653}, 90.00},
                                              {{-4.412, 4.107, 3.835}, -41.14},
                                              {{-5.815, -6.007, 2.405}, 46.41}};
  expectSame(*set, expected);
}

TEST(StartSampler, DifferentSetsDiffer) {
  const Fixture f = load("box_small.yaml");
  auto sampler = StartSampler::build(f.mesh, startSetConfigFor(f.scenario));
  ASSERT_TRUE(sampler) << sampler.error().message();
  std::vector<Eigen::Vector3d> firsts;
  for (std::uint64_t k = 1; k <= 8; ++k) {
    const auto set = sampler->draw(k, 2);
    ASSERT_TRUE(set) << set.error().message();
    for (const auto& p : firsts) EXPECT_NE(p, (*set)[0].position) << k;
    firsts.push_back((*set)[0].position);
  }
  EXPECT_FALSE(sampler->draw(0, 2).ok());  // 0 is the scenario's own starts
}

// Every pose of several sets on the procedural power plant (halls, flues, gantries, narrow
// passages) keeps every constraint, checked independently of the sampler.
TEST(StartSampler, ConstraintsHoldOnThePowerPlant) {
  const Fixture f = load("S1_builtin.yaml");
  const StartSetConfig cfg = startSetConfigFor(f.scenario);
  EXPECT_DOUBLE_EQ(cfg.min_separation_m, 3.0);
  EXPECT_DOUBLE_EQ(cfg.max_elevation_deg, 25.0);
  auto sampler = StartSampler::build(f.mesh, cfg);
  ASSERT_TRUE(sampler) << sampler.error().message();
  auto full = RaycastScene::build(f.mesh);
  auto structure = RaycastScene::build(structureOf(f.mesh));
  ASSERT_TRUE(full && structure);
  const double r = f.scenario.uav.collision_radius;
  for (std::uint64_t k = 1; k <= 6; ++k) {
    const auto set = sampler->draw(k, 5);
    ASSERT_TRUE(set) << set.error().message();
    for (std::size_t i = 0; i < set->size(); ++i) {
      const Eigen::Vector3d p = (*set)[i].position;
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(p[a], f.scenario.bounds.min[a] + r) << k << " " << i;
        EXPECT_LE(p[a], f.scenario.bounds.max[a] - r) << k << " " << i;
      }
      const ClosestPoint any = full->closestPoint(p.cast<float>());
      EXPECT_GE(any.distance, 1.5 * r) << k << " " << i;
      const ClosestPoint s = structure->closestPoint(p.cast<float>());
      EXPECT_LE(s.distance, f.scenario.camera.max_range - 1.0) << k << " " << i;
      EXPECT_GE(s.distance, f.scenario.camera.min_range) << k << " " << i;
      const Eigen::Vector3d d = s.point.cast<double>() - p;
      EXPECT_LE(std::atan2(std::abs(d.z()), std::hypot(d.x(), d.y())),
                25.0 * std::numbers::pi / 180)
          << k << " " << i;
      const double yaw = std::atan2(d.y(), d.x()) * 180.0 / std::numbers::pi;
      EXPECT_NEAR(std::remainder((*set)[i].yaw_deg - yaw, 360.0), 0.0, 0.01) << k << " " << i;
      // Outside: some ray up or along the horizon leaves the scene.
      int escaping = 0;
      for (int j = 0; j < 64; ++j) {
        const double az = 2 * std::numbers::pi * j / 16, el = (j / 16) * 0.4;
        Ray ray;
        ray.origin = p.cast<float>();
        ray.direction =
            Eigen::Vector3f(std::cos(az) * std::cos(el), std::sin(az) * std::cos(el), std::sin(el));
        escaping += full->occluded(ray) ? 0 : 1;
      }
      EXPECT_GT(escaping, 0) << k << " " << i;
      for (std::size_t j = 0; j < i; ++j) {
        EXPECT_GE((p - (*set)[j].position).norm(), 3.0) << k << " " << i << " " << j;
      }
    }
  }
}

// The real power plant has no ground plane: starts are drawn all the same (skips without it).
TEST(StartSampler, DrawsOnTheRealPowerPlant) {
  const char* scenes = std::getenv("GS_SCENE_DIR");
  if (scenes == nullptr || !fs::exists(fs::path(scenes) / "powerplant_65m.ply")) {
    GTEST_SKIP() << "GS_SCENE_DIR lacks powerplant_65m.ply (../shared/scenes); skipping";
  }
  auto s = protocol::loadScenario(scenarioDir() / "S1_powerplant.yaml");
  ASSERT_TRUE(s);
  auto mesh = loadScene(*s, scenes);
  ASSERT_TRUE(mesh) << mesh.error().message();
  auto sampler = StartSampler::build(*mesh, startSetConfigFor(*s));
  ASSERT_TRUE(sampler) << sampler.error().message();
  auto full = RaycastScene::build(*mesh);
  ASSERT_TRUE(full);
  for (std::uint64_t k = 1; k <= 3; ++k) {
    const auto set = sampler->draw(k, 5);
    ASSERT_TRUE(set) << set.error().message();
    for (const auto& start : *set) {
      const ClosestPoint c = full->closestPoint(start.position.cast<float>());
      EXPECT_GE(c.distance, 1.5) << k;
      EXPECT_LE(c.distance, 7.0) << k;
    }
  }
}

TEST(StartSampler, RefusesInsideAClosedHallAndExplainsAFailure) {
  // A closed 12 x 12 x 20 m hall on a ground plane: its centre is 6 m from the walls (in
  // camera range, horizontal) and clear of every surface, but inside.
  TriangleMesh scene = makeGroundPlane({-30, -30}, {30, 30}, 0.f);
  scene.append(makeBox({-6, -6, 0}, {6, 6, 20}));
  StartSetConfig cfg;
  cfg.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-20, -20, 0), Eigen::Vector3d(20, 20, 25));
  auto sampler = StartSampler::build(scene, cfg);
  ASSERT_TRUE(sampler) << sampler.error().message();
  EXPECT_EQ(sampler->check({0, 0, 10}, {}), StartReject::kInside);
  double yaw = 0.0;
  EXPECT_EQ(sampler->check({9, 0, 10}, {}, &yaw), StartReject::kNone);
  EXPECT_DOUBLE_EQ(yaw, 180.0);  // facing the wall at x = 6
  EXPECT_EQ(sampler->check({9, 0, 10}, {{{9, 2, 10}, 0.0}}), StartReject::kSeparation);
  EXPECT_EQ(sampler->check({6.5, 0, 10}, {}), StartReject::kClearance);
  EXPECT_EQ(sampler->check({15, 0, 10}, {}), StartReject::kRange);
  EXPECT_EQ(sampler->check({0, 0, 24.5}, {}), StartReject::kBounds);
  EXPECT_EQ(sampler->check({0, 0, 23.5}, {}), StartReject::kElevation);  // the roof below
  // More UAVs than fit at 3 m within camera range: a clear error, not a hang.
  cfg.max_draws_per_uav = 500;
  auto tight = StartSampler::build(scene, cfg);
  ASSERT_TRUE(tight);
  const auto fail = tight->draw(1, 2000);
  ASSERT_FALSE(fail.ok());
  EXPECT_NE(fail.error().message().find("no valid start for UAV"), std::string::npos)
      << fail.error().message();
  EXPECT_NE(fail.error().message().find("too close to another start"), std::string::npos)
      << fail.error().message();
}

TEST(StartSampler, ScenarioCopyHasTheStartsAndAnAbsoluteMesh) {
  const std::vector<UavStartSpec> starts = {{{-3.25, 4.125, 1.5}, -90.5}, {{5, -6, 2.75}, 12.25}};
  const fs::path file = scenarioDir() / "box_small.yaml";
  auto s = protocol::loadScenario(file);
  ASSERT_TRUE(s);
  auto yaml = scenarioWithStarts(readFile(file), *s, starts);
  ASSERT_TRUE(yaml) << yaml.error().message();
  auto back = protocol::parseScenario(*yaml, fs::temp_directory_path());
  ASSERT_TRUE(back) << back.error().message() << "\n" << *yaml;
  expectSame(back->uavs, starts);
  EXPECT_EQ(back->name, s->name);
  EXPECT_EQ(back->scene.builtin, "box");
  EXPECT_DOUBLE_EQ(back->uav.collision_radius, s->uav.collision_radius);
  EXPECT_DOUBLE_EQ(back->camera.max_range, s->camera.max_range);
  EXPECT_EQ(back->bounds.max, s->bounds.max);

  // A mesh scene found through the scene folder is written with its absolute path.
  const fs::path dir = fs::temp_directory_path() / "gs_start_sampler_scenes";
  fs::create_directories(dir);
  std::ofstream(dir / "powerplant_65m.ply") << "ply\n";
  const fs::path real = scenarioDir() / "S1_powerplant.yaml";
  auto plant = protocol::loadScenario(real);
  ASSERT_TRUE(plant);
  auto copy = scenarioWithStarts(readFile(real), *plant, starts, dir);
  ASSERT_TRUE(copy) << copy.error().message();
  auto parsed = protocol::parseScenario(*copy, "/nonexistent");
  ASSERT_TRUE(parsed) << parsed.error().message();
  EXPECT_EQ(parsed->scene.mesh, fs::absolute(dir / "powerplant_65m.ply").string());
  EXPECT_TRUE(protocol::resolveMeshPath(*parsed).ok());
  expectSame(parsed->uavs, starts);
  EXPECT_DOUBLE_EQ(parsed->timeout_s, plant->timeout_s);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gs::experiments
