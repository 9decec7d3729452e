#include "gs/mapping/mesh_layer.h"

#include "analytic_scene.h"
#include "gs/mapping/tsdf_integrator.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <assimp/Importer.hpp>

#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>

namespace gs::mapping {
namespace {

// A sphere of radius 1 seen from a ring of eight poses; meshes rebuilt incrementally. Every test
// runs on a map from ray casting and on one from projective integration.
class SphereMesh : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    scene_.spheres.push_back({Eigen::Vector3d(0, 0, 0), 1.0});
    const auto k = testing::defaultIntrinsics(160, 120, 120, 0.2, 6.0);
    for (int i = 0; i < 8; ++i) {
      const double a = i * M_PI / 4;
      const Eigen::Vector3d eye(3 * std::cos(a), 3 * std::sin(a), (i % 2) ? 1.0 : -1.0);
      testing::RenderedFrame f;
      testing::render(scene_, testing::lookAt(eye, Eigen::Vector3d::Zero()), k, 160, 120, &f);
      const IntegrationResult r = integrator_.integrate(f.frame);
      ASSERT_TRUE(r.ok());
      mesh_.update(r.changed_blocks);
    }
  }
  static TsdfIntegrator::Config integratorConfig() {
    TsdfIntegrator::Config c;
    c.projective = GetParam();
    return c;
  }
  static TsdfLayer::Config config() {
    TsdfLayer::Config c;
    c.voxel_size = 0.1;
    return c;
  }
  testing::AnalyticScene scene_;
  TsdfLayer layer_{config()};
  TsdfIntegrator integrator_{&layer_, integratorConfig()};
  MeshLayer mesh_{&layer_};
};

INSTANTIATE_TEST_SUITE_P(Integration, SphereMesh, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return i.param ? std::string("Projective") : std::string("RayCast");
                         });

TEST_P(SphereMesh, VerticesLieOnAnalyticSurface) {
  const Mesh m = mesh_.extract();
  ASSERT_GT(m.triangles.size(), 500u);
  double sum = 0.0, worst = 0.0, signed_sum = 0.0;
  for (const auto& p : m.vertices) {
    const double e = std::abs(scene_.signedDistance(p.cast<double>()));
    sum += e;
    signed_sum += scene_.signedDistance(p.cast<double>());
    worst = std::max(worst, e);
  }
  const double v = layer_.voxelSize();
  std::printf("mean |e| %.4f  mean e %.4f  max %.4f (voxels)\n", sum / m.vertices.size() / v,
              signed_sum / m.vertices.size() / v, worst / v);
  EXPECT_LT(sum / m.vertices.size(), 0.1 * v);
  EXPECT_LT(worst, 0.5 * v);
}

TEST_P(SphereMesh, NormalsAndWindingPointOutwards) {
  const Mesh m = mesh_.extract();
  std::size_t good_normals = 0, good_faces = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    if (m.normals[i].dot(m.vertices[i].normalized()) > 0.9f) ++good_normals;
  }
  for (const auto& t : m.triangles) {
    const Eigen::Vector3f n =
        (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
    const Eigen::Vector3f c = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0f;
    if (n.dot(c) > 0.0f) ++good_faces;
  }
  EXPECT_GT(good_normals, 0.98 * m.vertices.size());
  EXPECT_GT(good_faces, 0.98 * m.triangles.size());
}

TEST_P(SphereMesh, WeldedAcrossBlocksAndManifoldEdges) {
  const Mesh m = mesh_.extract();
  std::set<std::tuple<float, float, float>> unique;
  for (const auto& p : m.vertices) unique.insert({p.x(), p.y(), p.z()});
  EXPECT_EQ(unique.size(), m.vertices.size());  // no duplicated border vertices
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const auto a = t[k], b = t[(k + 1) % 3];
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  std::size_t interior = 0;
  for (const auto& [e, n] : edges) {
    EXPECT_LE(n, 2);
    interior += n == 2;
  }
  EXPECT_GT(interior, 0.95 * edges.size());  // nearly closed: the sphere was seen all round
}

TEST_P(SphereMesh, IncrementalEqualsRecompute) {
  MeshLayer full(&layer_);
  full.recomputeAll();
  const Mesh a = mesh_.extract(), b = full.extract();
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i) EXPECT_EQ(a.vertices[i], b.vertices[i]);
  EXPECT_EQ(a.triangles, b.triangles);
}

TEST_P(SphereMesh, PlyOpensInAssimpWithSameCounts) {
  const Mesh m = mesh_.extract();
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("gs_mesh_test_" + std::to_string(getpid()) + ".ply"))
                               .string();
  ASSERT_TRUE(writePly(m, path).ok());
  Assimp::Importer importer;
  const aiScene* s = importer.ReadFile(path, aiProcess_JoinIdenticalVertices);
  ASSERT_NE(s, nullptr) << importer.GetErrorString();
  ASSERT_EQ(s->mNumMeshes, 1u);
  EXPECT_EQ(s->mMeshes[0]->mNumVertices, m.vertices.size());
  EXPECT_EQ(s->mMeshes[0]->mNumFaces, m.triangles.size());
  EXPECT_TRUE(s->mMeshes[0]->HasNormals());
  std::remove(path.c_str());
}

TEST(MeshLayer, MinCornerWeightSuppressesWeakCubes) {
  TsdfLayer::Config c;
  c.voxel_size = 0.1;
  TsdfLayer layer(c);
  testing::AnalyticScene scene;
  scene.planes.push_back({Eigen::Vector3d(-1, 0, 0), -3.0});
  testing::RenderedFrame f;
  testing::render(scene, testing::lookAt({0, 0, 0}, {1, 0, 0}),
                  testing::defaultIntrinsics(80, 60, 80, 0.2, 6.0), 80, 60, &f);
  ASSERT_TRUE(TsdfIntegrator(&layer).integrate(f.frame).ok());
  MeshLayer loose(&layer, {0.0f}), strict(&layer, {1.0e6f});
  loose.recomputeAll();
  strict.recomputeAll();
  EXPECT_GT(loose.extract().triangles.size(), 0u);
  EXPECT_EQ(strict.extract().triangles.size(), 0u);
}

}  // namespace
}  // namespace gs::mapping
