// Each mesh format loads from a tiny file written here; PLY round-trips through our writer.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "gs/sim/mesh_io.h"
#include "gs/sim/mesh_primitives.h"

namespace fs = std::filesystem;
using gs::sim::loadMesh;
using gs::sim::TriangleMesh;

namespace {

fs::path tempFile(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("gs_sim_mesh_io_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

void writeText(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// A unit right triangle in the xy plane plus one more triangle making a unit square.
constexpr const char* kObj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n";

constexpr const char* kStl =
    "solid t\n"
    " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 2 0 0\n   vertex 0 3 0\n"
    "  endloop\n endfacet\nendsolid t\n";

// Collada, inches, Z up: a 10 x 10 inch square at height 100 inches.
constexpr const char* kDae = R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="inch" meter="0.0254"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="g" name="g"><mesh>
      <source id="g-pos"><float_array id="g-pos-array" count="12">0 0 100 10 0 100 10 10 100 0 10 100</float_array>
        <technique_common><accessor source="#g-pos-array" count="4" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="g-vtx"><input semantic="POSITION" source="#g-pos"/></vertices>
      <triangles count="2"><input semantic="VERTEX" source="#g-vtx" offset="0"/><p>0 1 2 0 2 3</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes><visual_scene id="s" name="s">
    <node id="n" name="n"><instance_geometry url="#g"/></node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";

}  // namespace

TEST(MeshIo, LoadsObj) {
  const auto p = tempFile("square.obj");
  writeText(p, kObj);
  auto mesh = loadMesh(p);
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->numTriangles(), 2u);
  EXPECT_NEAR(mesh->area(), 1.0, 1e-6);
}

TEST(MeshIo, LoadsAsciiStl) {
  const auto p = tempFile("tri.stl");
  writeText(p, kStl);
  auto mesh = loadMesh(p);
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->numTriangles(), 1u);
  EXPECT_NEAR(mesh->area(), 3.0, 1e-6);
}

TEST(MeshIo, ColladaUnitsAndUpAxisAreHonoured) {
  const auto p = tempFile("square.dae");
  writeText(p, kDae);
  gs::sim::MeshFileInfo info;
  auto mesh = loadMesh(p, &info);
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_TRUE(info.has_units);
  EXPECT_EQ(mesh->numTriangles(), 2u);
  const auto box = mesh->bounds();
  // 10 inches = 0.254 m square, lying flat at z = 100 inches = 2.54 m.
  EXPECT_NEAR(box.sizes().x(), 0.254, 1e-5);
  EXPECT_NEAR(box.sizes().y(), 0.254, 1e-5);
  EXPECT_NEAR(box.min().z(), 2.54, 1e-5);
  EXPECT_NEAR(box.max().z(), 2.54, 1e-5);
}

TEST(MeshIo, PlyRoundTrip) {
  const TriangleMesh box = gs::sim::makeBox({-1, -2, 0}, {1, 2, 3});
  const auto p = tempFile("box.ply");
  ASSERT_FALSE(gs::sim::writePly(box, p).has_value());
  auto mesh = loadMesh(p);
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->numTriangles(), 12u);
  EXPECT_NEAR(mesh->area(), box.area(), 1e-4);
  EXPECT_TRUE(mesh->bounds().isApprox(box.bounds()));
}

TEST(MeshIo, ClearErrors) {
  auto missing = loadMesh("/nonexistent/file.ply");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("not found"), std::string::npos);
  const auto p = tempFile("garbage.ply");
  writeText(p, "this is not a mesh");
  EXPECT_FALSE(loadMesh(p));
  EXPECT_TRUE(gs::sim::writePly(TriangleMesh{}, "/nonexistent/dir/x.ply").has_value());
}
