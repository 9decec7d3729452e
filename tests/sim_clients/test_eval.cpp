// gs-eval's library: identical meshes, a known offset, half the surface missing, and a box
// hidden inside a closed box.
#include <gtest/gtest.h>

#include "gs/sim/eval.h"
#include "gs/sim/mesh_primitives.h"
#include "gs/sim/scenes.h"

using Eigen::Vector3f;
using gs::sim::EvalConfig;
using gs::sim::TriangleMesh;

namespace {

EvalConfig config(double voxel = 0.3) {
  EvalConfig c;
  c.voxel = voxel;
  c.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-10, -10, 0), Eigen::Vector3d(10, 10, 10));
  c.min_range = 1.0;
  c.max_range = 8.0;
  c.collision_radius = 0.5;
  c.threads = 2;
  return c;
}

// A vertical 10 x 4 m wall in the plane x = 0, finely tessellated.
TriangleMesh wall() {
  TriangleMesh m = gs::sim::makeGroundPlane({-5, 1}, {5, 5}, 0.f, 40, 16);
  for (auto& v : m.vertices) v = Vector3f(0.f, v.x(), v.y());  // (x, y, 0) -> (0, x, y)
  return m;
}

}  // namespace

TEST(Eval, SamplingDensity) {
  const TriangleMesh box = gs::sim::makeBox({0, 0, 0}, {2, 3, 4});
  const auto pts = gs::sim::sampleSurface(box, 0.1, 3);
  EXPECT_NEAR(static_cast<double>(pts.size()), box.area() / 0.01, 0.02 * box.area() / 0.01);
  Eigen::AlignedBox3f grown = box.bounds();
  grown.extend(Vector3f::Constant(-1e-4f)).extend(Vector3f(2, 3, 4) + Vector3f::Constant(1e-4f));
  for (const auto& p : pts) ASSERT_TRUE(grown.contains(p.position));
}

TEST(Eval, IdenticalMeshesFullCoverageNoError) {
  auto scene = gs::sim::builtinScene("box");
  ASSERT_TRUE(scene);
  auto r = gs::sim::evaluate(*scene, *scene, config());
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_GT(r->visible_samples, 10000u);
  EXPECT_LT(r->visible_samples, r->gt_samples);  // ground under the box, bottom sides pruned
  EXPECT_DOUBLE_EQ(r->coverage_pct, 100.0);
  EXPECT_NEAR(r->error_mean_cm, 0.0, 0.02);
  EXPECT_NEAR(r->rmse_cm, 0.0, 0.05);
  EXPECT_NEAR(r->spurious_pct, 0.0, 1e-9);
}

TEST(Eval, OffsetAlongNormalsIsSignedError) {
  const TriangleMesh gt = gs::sim::makeBox({-2, -2, 0}, {2, 2, 3});
  // The reconstruction sits 2 cm outside every visible face (the outward side is seen).
  const TriangleMesh rec = gs::sim::makeBox({-2.02f, -2.02f, -0.02f}, {2.02f, 2.02f, 3.02f});
  auto r = gs::sim::evaluate(gt, rec, config());
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_DOUBLE_EQ(r->coverage_pct, 100.0);
  EXPECT_NEAR(r->error_mean_cm, 2.0, 0.2);
  EXPECT_NEAR(r->rmse_cm, 2.0, 0.2);
  EXPECT_NEAR(r->c2m_mean_cm, 2.0, 0.2);
  // Inside instead: negative.
  const TriangleMesh inner = gs::sim::makeBox({-1.98f, -1.98f, 0.02f}, {1.98f, 1.98f, 2.98f});
  r = gs::sim::evaluate(gt, inner, config());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->error_mean_cm, -2.0, 0.2);
}

TEST(Eval, HalfTheSurfaceRemovedHalvesCoverage) {
  const TriangleMesh gt = wall();
  TriangleMesh rec;
  rec.vertices = gt.vertices;
  for (std::size_t f = 0; f < gt.faces.size(); ++f) {
    const auto& t = gt.faces[f];
    const float cy = (gt.vertices[t[0]].y() + gt.vertices[t[1]].y() + gt.vertices[t[2]].y()) / 3;
    if (cy < 0.f) rec.faces.push_back(t);
  }
  auto r = gs::sim::evaluate(gt, rec, config());
  ASSERT_TRUE(r) << r.error().message();
  // Both sides of a free-standing wall are visible: two samples per point.
  EXPECT_GT(r->visible_samples, 1.8 * r->gt_samples);
  // A strip e_max wide past the cut still counts as covered: 0.26 / 10 m.
  EXPECT_NEAR(r->coverage_pct, 50.0 + 100.0 * 0.26 / 10.0, 2.0);
  EXPECT_NEAR(r->error_mean_cm, 0.0, 0.05);
  EXPECT_DOUBLE_EQ(r->spurious_pct, 0.0);
}

// The prepared reference evaluates many reconstructions exactly as evaluate() does each.
TEST(Eval, PreparedReferenceMatchesOneShotEvaluation) {
  const TriangleMesh gt = wall();
  TriangleMesh half;
  half.vertices = gt.vertices;
  for (const auto& t : gt.faces) {
    if (gt.vertices[t[0]].y() + gt.vertices[t[1]].y() + gt.vertices[t[2]].y() < 0.f) {
      half.faces.push_back(t);
    }
  }
  auto ref = gs::sim::EvalReference::build(gt, config());
  ASSERT_TRUE(ref) << ref.error().message();
  for (const TriangleMesh* rec : std::vector<const TriangleMesh*>{&half, &gt}) {
    auto once = gs::sim::evaluate(gt, *rec, config());
    auto again = ref->evaluate(*rec);
    ASSERT_TRUE(once && again);
    EXPECT_EQ(again->visible_samples, once->visible_samples);
    EXPECT_EQ(again->covered_samples, once->covered_samples);
    EXPECT_DOUBLE_EQ(again->rmse_cm, once->rmse_cm);
  }
  EXPECT_LT(ref->evaluate(half)->coverage_pct, ref->evaluate(gt)->coverage_pct);
  EXPECT_DOUBLE_EQ(ref->evaluate(TriangleMesh{})->coverage_pct, 0.0);
  EXPECT_FALSE(gs::sim::EvalReference::build(TriangleMesh{}, config()));
}

TEST(Eval, BoxInsideClosedBoxContributesNothing) {
  TriangleMesh gt = gs::sim::makeBox({-3, -3, 0.5f}, {3, 3, 6.5f});
  gt.append(gs::sim::makeBox({-1, -1, 2}, {1, 1, 4}));
  EvalConfig c = config();
  c.keep_samples = true;
  auto r = gs::sim::evaluate(gt, gt, c);
  ASSERT_TRUE(r) << r.error().message();
  ASSERT_GT(r->visible_samples, 0u);
  const Eigen::AlignedBox3f outer(Vector3f(-3, -3, 0.5f), Vector3f(3, 3, 6.5f));
  for (const auto& s : r->samples) {
    // Only the outer box's outside: on its surface, normal pointing out of it.
    const Vector3f out = s.position + 0.05f * s.normal;
    ASSERT_FALSE(outer.contains(out)) << s.position.transpose() << " n " << s.normal.transpose();
    ASSERT_FALSE(Eigen::AlignedBox3f(Vector3f(-1.01f, -1.01f, 1.99f), Vector3f(1.01f, 1.01f, 4.01f))
                     .contains(s.position));
  }
  // All six outside faces (the underside is seen at a slant from beside the box).
  const double outer_area = 6 * 6 * 6;
  EXPECT_NEAR(r->visible_samples / (outer_area / (0.1 * 0.1)), 1.0, 0.05);
}

TEST(Eval, BadConfigIsAnError) {
  const TriangleMesh box = gs::sim::makeBox({0, 0, 0}, {1, 1, 1});
  EvalConfig c = config();
  c.voxel = 0;
  EXPECT_FALSE(gs::sim::evaluate(box, box, c));
  c = config();
  c.min_range = 5;
  c.max_range = 2;
  EXPECT_FALSE(gs::sim::evaluate(box, box, c));
  EXPECT_FALSE(gs::sim::evaluate(TriangleMesh{}, box, config()));
}

TEST(Eval, ConfigForAScenarioTakesItsVoxelBoundsCameraAndClearance) {
  gs::protocol::Scenario s;
  s.map.voxel = 0.15;
  s.bounds.min = Eigen::Vector3d(-15, -17, 0);
  s.bounds.max = Eigen::Vector3d(15, 17, 65);
  s.camera.min_range = 1.0;
  s.camera.max_range = 5.0;
  s.camera.fov_v_deg = 50.0;
  s.uav.collision_radius = 1.5;
  const EvalConfig c = gs::sim::evalConfigFor(s);
  EXPECT_DOUBLE_EQ(c.voxel, 0.15);
  ASSERT_TRUE(c.bounds.has_value());
  EXPECT_EQ(c.bounds->min(), s.bounds.min);
  EXPECT_EQ(c.bounds->max(), s.bounds.max);
  EXPECT_DOUBLE_EQ(c.min_range, 1.0);
  EXPECT_DOUBLE_EQ(c.max_range, 5.0);
  EXPECT_DOUBLE_EQ(c.max_elevation_deg, 25.0);  // half the vertical FOV
  EXPECT_DOUBLE_EQ(c.collision_radius, 1.5);
  // The rest stays at the defaults (sampling at r_v / 3, seed 1).
  EXPECT_DOUBLE_EQ(c.sample_spacing, EvalConfig{}.sample_spacing);
  EXPECT_EQ(c.seed, EvalConfig{}.seed);
}
