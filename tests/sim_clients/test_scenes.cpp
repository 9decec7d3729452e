// Scene transforms as documented, the built-in scenes' shapes, and the real scenes when the
// scene directory is present.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "gs/protocol/scenario.h"
#include "gs/sim/mesh_primitives.h"
#include "gs/sim/scenes.h"

namespace fs = std::filesystem;
using gs::protocol::SceneSpec;
using gs::sim::TriangleMesh;

namespace {

TriangleMesh unitBoxAt(float x, float y, float z) {
  return gs::sim::makeBox({x, y, z}, {x + 1, y + 2, z + 3});
}

std::string sceneDir() {
  const char* d = std::getenv("GS_SCENE_DIR");
  return d != nullptr ? d : "";
}

}  // namespace

TEST(SceneTransform, UpAxisYBecomesZ) {
  TriangleMesh m = unitBoxAt(0, 0, 0);  // extents 1 x 2 x 3; y is "up" in the file
  SceneSpec spec;
  spec.up = 'y';
  ASSERT_FALSE(gs::sim::applySceneTransform(m, spec));
  const auto box = m.bounds();
  EXPECT_NEAR(box.sizes().x(), 1.f, 1e-6);
  EXPECT_NEAR(box.sizes().y(), 3.f, 1e-6);
  EXPECT_NEAR(box.sizes().z(), 2.f, 1e-6);
  EXPECT_NEAR(box.min().z(), 0.f, 1e-6);  // file y in [0, 2] -> z in [0, 2]
  EXPECT_NEAR(box.max().y(), 0.f, 1e-6);  // file z in [0, 3] -> y in [-3, 0]
}

TEST(SceneTransform, UpAxisXBecomesZ) {
  TriangleMesh m = unitBoxAt(0, 0, 0);
  SceneSpec spec;
  spec.up = 'x';
  ASSERT_FALSE(gs::sim::applySceneTransform(m, spec));
  EXPECT_TRUE(m.bounds().sizes().isApprox(Eigen::Vector3f(2, 3, 1)));
}

TEST(SceneTransform, ScaleCentreGroundTranslate) {
  TriangleMesh m = unitBoxAt(5, 5, 5);
  SceneSpec spec;
  spec.scale = 2.0;
  spec.center_xy = true;
  spec.ground_to_zero = true;
  spec.translation = Eigen::Vector3d(1, -1, 0.5);
  ASSERT_FALSE(gs::sim::applySceneTransform(m, spec));
  const auto box = m.bounds();
  EXPECT_TRUE(box.sizes().isApprox(Eigen::Vector3f(2, 4, 6)));
  EXPECT_NEAR(box.center().x(), 1.f, 1e-5);
  EXPECT_NEAR(box.center().y(), -1.f, 1e-5);
  EXPECT_NEAR(box.min().z(), 0.5f, 1e-5);
}

TEST(SceneTransform, FitIsUniformIntoTheBox) {
  TriangleMesh m = unitBoxAt(0, 0, 0);  // 1 x 2 x 3
  SceneSpec spec;
  spec.fit = Eigen::Vector3d(10, 10, 0);  // z ignored: x limits? 10/1, y 10/2 -> s = 5
  ASSERT_FALSE(gs::sim::applySceneTransform(m, spec));
  EXPECT_TRUE(m.bounds().sizes().isApprox(Eigen::Vector3f(5, 10, 15)));
  spec.fit = Eigen::Vector3d(0, 0, 0);
  EXPECT_TRUE(gs::sim::applySceneTransform(m, spec).has_value());
  spec.fit.reset();
  spec.scale = -1;
  EXPECT_TRUE(gs::sim::applySceneTransform(m, spec).has_value());
  spec.scale = 1;
  spec.up = 'q';
  EXPECT_TRUE(gs::sim::applySceneTransform(m, spec).has_value());
}

TEST(BuiltinScenes, AllBuildAndHaveTheDocumentedSize) {
  for (const auto& name : gs::sim::builtinSceneNames()) {
    auto m = gs::sim::builtinScene(name);
    ASSERT_TRUE(m) << name << ": " << m.error().message();
    EXPECT_GT(m->numTriangles(), 10u) << name;
    EXPECT_NEAR(m->bounds().min().z(), 0.f, 1e-5) << name;
  }
  auto plant = gs::sim::builtinScene("powerplant");
  ASSERT_TRUE(plant);
  // Without the ground plane: build a box of everything above z = 0.01.
  Eigen::AlignedBox3f structures;
  for (const auto& f : plant->faces) {
    for (int k = 0; k < 3; ++k) {
      const auto& v = plant->vertices[f[k]];
      if (v.z() > 0.01f) structures.extend(v);
    }
  }
  EXPECT_NEAR(structures.sizes().x(), 65.f, 0.5f);
  EXPECT_GE(structures.max().z(), 29.f);  // flues rise above the 15 m hall
  auto statue = gs::sim::builtinScene("statue");
  ASSERT_TRUE(statue);
  EXPECT_NEAR(statue->bounds().max().z(), 60.f, 0.5f);
  EXPECT_FALSE(gs::sim::builtinScene("nope"));
}

TEST(LoadScene, BuiltinAndErrors) {
  gs::protocol::Scenario s;
  s.scene.builtin = "box";
  auto m = gs::sim::loadScene(s);
  ASSERT_TRUE(m) << m.error().message();
  s.scene.mesh = "x.ply";
  EXPECT_FALSE(gs::sim::loadScene(s.scene, {}));  // both set
  s.scene.builtin.clear();
  s.scene.mesh = "/nonexistent/x.ply";
  EXPECT_FALSE(gs::sim::loadScene(s));
}

TEST(RealScenes, LoadWithTheDocumentedExtents) {
  const std::string dir = sceneDir();
  if (dir.empty() || !fs::exists(fs::path(dir) / "powerplant_65m.ply")) {
    GTEST_SKIP() << "GS_SCENE_DIR (" << dir << ") lacks the real scenes; skipping";
  }
  SceneSpec spec;
  spec.mesh = "powerplant_65m.ply";
  auto plant = gs::sim::loadScene(spec, dir);
  ASSERT_TRUE(plant) << plant.error().message();
  EXPECT_NEAR(static_cast<double>(plant->numTriangles()), 4012.0, 2.0);  // degenerate ones dropped
  auto box = plant->bounds();
  EXPECT_NEAR(box.min().x(), -34.4f, 0.1f);
  EXPECT_NEAR(box.max().x(), 30.6f, 0.1f);
  EXPECT_NEAR(box.max().z(), 31.5f, 0.1f);

  spec.mesh = "liberty_60m.ply";
  auto liberty = gs::sim::loadScene(spec, dir);
  ASSERT_TRUE(liberty) << liberty.error().message();
  EXPECT_NEAR(liberty->bounds().max().z(), 60.f, 0.1f);

  // The original Collada is in inches, Z up: metres after loading.
  spec.mesh = "powerplant.dae";
  auto dae = gs::sim::loadScene(spec, dir);
  ASSERT_TRUE(dae) << dae.error().message();
  box = dae->bounds();
  EXPECT_NEAR(box.sizes().x(), 99.1f, 1.f);
  EXPECT_NEAR(box.sizes().y(), 64.6f, 1.f);
  EXPECT_NEAR(box.sizes().z(), 48.0f, 1.f);
  // Fit into the paper's 65 m width.
  spec.fit = Eigen::Vector3d(65, 0, 0);
  dae = gs::sim::loadScene(spec, dir);
  ASSERT_TRUE(dae);
  EXPECT_NEAR(dae->bounds().sizes().x(), 65.f, 0.01f);

  spec = SceneSpec{};
  spec.mesh = "liberty.stl";
  spec.fit = Eigen::Vector3d(0, 0, 60);
  spec.center_xy = true;
  spec.ground_to_zero = true;
  auto stl = gs::sim::loadScene(spec, dir);
  ASSERT_TRUE(stl) << stl.error().message();
  EXPECT_NEAR(stl->bounds().sizes().z(), 60.f, 0.01f);
  EXPECT_NEAR(stl->bounds().min().z(), 0.f, 1e-3f);
}
