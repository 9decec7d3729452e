// The PLY reader on files built byte by byte here: every format, the byte sequences Assimp
// misreads, and each kind of malformed input with the error it must name.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "gs/sim/mesh_io.h"
#include "gs/sim/mesh_primitives.h"
#include "gs/sim/ply_reader.h"

namespace fs = std::filesystem;
using gs::sim::parsePly;
using gs::sim::TriangleMesh;

namespace {

template <typename T>
void put(std::string* out, T v, bool big_endian = false) {
  char raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));
  if (big_endian) std::reverse(raw, raw + sizeof(T));
  out->append(raw, sizeof(T));
}

// A binary little-endian PLY like the mapper's: float x, y, z, nx, ny, nz, uchar/int faces.
std::string binaryPly(const std::vector<Eigen::Vector3f>& vertices,
                      const std::vector<Eigen::Vector3i>& faces) {
  std::string s = "ply\nformat binary_little_endian 1.0\ncomment test\nelement vertex " +
                  std::to_string(vertices.size()) +
                  "\nproperty float x\nproperty float y\nproperty float z\n"
                  "property float nx\nproperty float ny\nproperty float nz\n"
                  "element face " +
                  std::to_string(faces.size()) +
                  "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : vertices) {
    for (int i = 0; i < 3; ++i) put(&s, v[i]);
    for (float n : {0.0f, 0.0f, 1.0f}) put(&s, n);
  }
  for (const auto& f : faces) {
    put<std::uint8_t>(&s, 3);
    for (int i = 0; i < 3; ++i) put<std::int32_t>(&s, f[i]);
  }
  return s;
}

// x of the first vertex whose first stored byte is `b` (little endian: the lowest byte).
float floatStartingWith(unsigned char b) {
  return std::bit_cast<float>(std::uint32_t{0x41dc6f00} | b);
}

fs::path tempFile(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("gs_ply_reader_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

}  // namespace

// Assimp 5.2.5 returns zero vertices and empty faces when the data starts with 0x0A; the
// other whitespace bytes are checked too, since a reader could skip any of them.
TEST(PlyReader, BinaryDataMayStartWithAWhitespaceByte) {
  for (unsigned char b : {0x09, 0x0a, 0x0d, 0x20}) {
    const std::vector<Eigen::Vector3f> v = {
        {floatStartingWith(b), 1.5f, -2.0f}, {3.0f, 0.25f, 4.0f}, {-1.0f, 7.0f, 2.0f}};
    const std::vector<Eigen::Vector3i> f = {{0, 1, 2}, {2, 1, 0}};
    const std::string bytes = binaryPly(v, f);
    ASSERT_EQ(static_cast<unsigned char>(bytes[bytes.find("end_header\n") + 11]), b);
    auto mesh = parsePly(bytes);
    ASSERT_TRUE(mesh) << mesh.error().message();
    ASSERT_EQ(mesh->vertices.size(), 3u);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(mesh->vertices[i], v[i]) << "byte " << int(b);
    ASSERT_EQ(mesh->faces.size(), 2u);
    EXPECT_EQ(mesh->faces[0], f[0]);
    EXPECT_EQ(mesh->faces[1], f[1]);

    // The same through loadMesh, the path gs-eval and `mission run` take.
    const auto p = tempFile("ws.ply");
    std::ofstream(p, std::ios::binary) << bytes;
    auto loaded = gs::sim::loadMesh(p);
    ASSERT_TRUE(loaded) << loaded.error().message();
    EXPECT_EQ(loaded->vertices[0], v[0]);
    EXPECT_EQ(loaded->numTriangles(), 2u);
  }
}

TEST(PlyReader, RoundTripsOurWriter) {
  TriangleMesh box = gs::sim::makeBox({-1, -2, 0}, {1, 2, 3});
  box.vertices[0].x() = floatStartingWith(0x0a);  // the byte that made Assimp abort
  const auto p = tempFile("box.ply");
  ASSERT_FALSE(gs::sim::writePly(box, p).has_value());
  auto mesh = gs::sim::readPly(p);
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->vertices, box.vertices);
  EXPECT_EQ(mesh->faces, box.faces);
}

TEST(PlyReader, AsciiWithCrlfQuadsAndExtraProperties) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment a unit square as one quad, and a line\r\n"
      "element vertex 4\r\nproperty double x\r\nproperty uchar red\r\nproperty double y\r\n"
      "property float z\r\nelement face 2\r\nproperty uchar flags\r\n"
      "property list uchar uint vertex_index\r\nend_header\r\n"
      "0 255 0 0\r\n1 255 0 0\r\n1 0 1 0\r\n0 0 1 0.0\r\n"
      "7 4 0 1 2 3\r\n7 2 0 1\r\n";
  auto mesh = parsePly(text);
  ASSERT_TRUE(mesh) << mesh.error().message();
  ASSERT_EQ(mesh->vertices.size(), 4u);
  EXPECT_EQ(mesh->vertices[2], Eigen::Vector3f(1, 1, 0));
  // The quad as a fan of two triangles; the 2-vertex line is no surface.
  ASSERT_EQ(mesh->faces.size(), 2u);
  EXPECT_EQ(mesh->faces[0], Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(mesh->faces[1], Eigen::Vector3i(0, 2, 3));
  EXPECT_NEAR(mesh->area(), 1.0, 1e-9);
}

TEST(PlyReader, BigEndianDoublesAndOtherElementsSkipped) {
  std::string s =
      "ply\nformat binary_big_endian 1.0\nelement material 1\nproperty short id\n"
      "property list ushort float params\nelement vertex 3\nproperty double x\n"
      "property double y\nproperty double z\nelement face 1\n"
      "property list uint8 int32 vertex_indices\nelement edge 1\nproperty int vertex1\n"
      "property int vertex2\nend_header\n";
  put<std::int16_t>(&s, 5, true);
  put<std::uint16_t>(&s, 2, true);
  put(&s, 0.5f, true);
  put(&s, 0.25f, true);
  for (double c : {0.0, 0.0, 1.0, 2.0, 0.0, 1.0, 0.0, 2.0, 1.0}) put(&s, c, true);
  put<std::uint8_t>(&s, 3);
  for (std::int32_t i : {0, 1, 2}) put(&s, i, true);
  put<std::int32_t>(&s, 0, true);
  put<std::int32_t>(&s, 1, true);
  auto mesh = parsePly(s);
  ASSERT_TRUE(mesh) << mesh.error().message();
  ASSERT_EQ(mesh->vertices.size(), 3u);
  EXPECT_EQ(mesh->vertices[1], Eigen::Vector3f(2, 0, 1));
  ASSERT_EQ(mesh->faces.size(), 1u);
  EXPECT_NEAR(mesh->area(), 2.0, 1e-6);
}

TEST(PlyReader, IdenticalPositionsAreMerged) {
  // Two triangles sharing an edge, written with their own copies of the shared vertices
  // (one of them as -0.0).
  const std::vector<Eigen::Vector3f> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0},
                                          {1, 0, 0}, {1, 1, 0}, {-0.0f, 1, 0}};
  auto mesh = parsePly(binaryPly(v, {{0, 1, 2}, {3, 4, 5}}));
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->vertices.size(), 4u);
  EXPECT_EQ(mesh->faces[1], Eigen::Vector3i(1, 3, 2));
}

// Found by fuzz/fuzz_ply: a finite double coordinate beyond float's range (1e300) passed the
// finiteness check and became an infinite vertex (the double -> float conversion out of range
// is undefined behaviour besides). It is refused now, naming the record and property.
TEST(PlyReader, DoubleCoordinatesBeyondFloatRangeAreRefused) {
  for (const char* big : {"1e300", "-3.5e38", "1e39"}) {
    const std::string text = std::string(
                                 "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\n"
                                 "property double y\nproperty double z\nelement face 1\n"
                                 "property list uchar int vertex_indices\nend_header\n"
                                 "0 0 0\n1 0 ") +
                             big + "\n0 1 0\n3 0 1 2\n";
    auto mesh = parsePly(text);
    ASSERT_FALSE(mesh) << big;
    EXPECT_EQ(mesh.error().field, "ply.vertex[1].z") << mesh.error().message();
    EXPECT_NE(mesh.error().reason.find("range of a float"), std::string::npos)
        << mesh.error().message();
  }
  // The largest float itself still reads.
  const std::string edge =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 3.4028234663852886e38\n0 1 0\n3 0 1 2\n";
  EXPECT_TRUE(parsePly(edge));
}

TEST(PlyReader, MalformedFilesNameWhatIsWrong) {
  const std::vector<Eigen::Vector3f> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::string good = binaryPly(v, {{0, 1, 2}});
  ASSERT_TRUE(parsePly(good));

  auto error = [](const std::string& bytes) {
    auto r = parsePly(bytes);
    return r ? std::string("(parsed)") : r.error().message();
  };
  auto contains = [](const std::string& haystack, const std::string& needle) {
    return haystack.find(needle) != std::string::npos;
  };
  EXPECT_TRUE(contains(error("solid x\n"), "not a PLY file"));
  EXPECT_TRUE(contains(error("ply\nformat ascii 1.0\nelement vertex 1\n"), "no end_header"));
  EXPECT_TRUE(contains(error("ply\nelement vertex 0\nend_header\n"), "no format line"));
  EXPECT_TRUE(
      contains(error("ply\nformat binary_middle_endian 1.0\nend_header\n"), "unknown format"));
  EXPECT_TRUE(contains(error("ply\nformat ascii 1.0\nproperty float x\nend_header\n"),
                       "property before any element"));
  EXPECT_TRUE(contains(error("ply\nformat ascii 1.0\nelement vertex -3\nend_header\n"), "line 3"));
  EXPECT_TRUE(contains(error("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\n"
                             "end_header\n0\n"),
                       "line 4"));
  EXPECT_TRUE(contains(error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                             "property float y\nend_header\n0 0\n"),
                       "needs scalar x, y and z"));
  EXPECT_TRUE(contains(error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                             "property float y\nproperty float z\nelement face 1\n"
                             "property list uchar float vertex_indices\nend_header\n"
                             "0 0 0\n3 0 0 0\n"),
                       "must be integers"));
  EXPECT_TRUE(contains(error("ply\nformat ascii 1.0\nelement face 0\nend_header\n"),
                       "has no vertex_indices"));
  EXPECT_TRUE(contains(error("ply\nformat ascii 1.0\nend_header\n"), "no vertex element"));

  // Truncated in the face record: the error names the element, record and property.
  const std::string cut = error(good.substr(0, good.size() - 2));
  EXPECT_TRUE(contains(cut, "ply.face[0].vertex_indices")) << cut;
  EXPECT_TRUE(contains(cut, "truncated")) << cut;
  // A count the file cannot hold is refused before anything is reserved for it.
  std::string huge = good;
  huge.replace(huge.find("element face 1"), 14, "element face 2000000000");
  EXPECT_TRUE(contains(error(huge), "cannot fit")) << error(huge);

  // Out-of-range and negative indices, a non-finite coordinate, a malformed ascii number.
  EXPECT_TRUE(contains(error(binaryPly(v, {{0, 1, 3}})), "out of range"))
      << error(binaryPly(v, {{0, 1, 3}}));
  EXPECT_TRUE(contains(error(binaryPly(v, {{0, -1, 2}})), "out of range"));
  const std::vector<Eigen::Vector3f> nan = {
      {0, 0, 0}, {std::numeric_limits<float>::quiet_NaN(), 0, 0}, {0, 1, 0}};
  const std::string nan_error = error(binaryPly(nan, {{0, 1, 2}}));
  EXPECT_TRUE(contains(nan_error, "ply.vertex[1].x")) << nan_error;
  EXPECT_TRUE(contains(nan_error, "finite")) << nan_error;
  EXPECT_TRUE(contains(error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                             "property float y\nproperty float z\nend_header\n0 0x1 0\n"),
                       "ply.vertex[0].y"));
  // An element without properties has empty records, however many it declares.
  std::string empty_records = good;
  empty_records.replace(empty_records.find("element face"), 12,
                        "element nothing 2000000000\nelement face");
  EXPECT_TRUE(parsePly(empty_records)) << error(empty_records);
  // A list longer than any polygon.
  std::string long_list =
      "ply\nformat binary_little_endian 1.0\nelement vertex 0\n"
      "property float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list int int vertex_indices\nend_header\n";
  put<std::int32_t>(&long_list, 1 << 30);
  EXPECT_TRUE(contains(error(long_list), "list length"));
}

TEST(PlyReader, FilesTooLargeOrMissingAreRefused) {
  const auto p = tempFile("big.ply");
  std::ofstream(p, std::ios::binary) << binaryPly({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
  gs::sim::PlyLimits limits;
  limits.max_file_bytes = 100;
  auto r = gs::sim::readPly(p, limits);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("limit"), std::string::npos);
  EXPECT_FALSE(gs::sim::readPly(tempFile("missing.ply")));
  // A point cloud is read, but has no triangles for loadMesh.
  std::ofstream(p) << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                      "property float y\nproperty float z\nend_header\n1 2 3\n";
  auto points = gs::sim::readPly(p);
  ASSERT_TRUE(points) << points.error().message();
  EXPECT_EQ(points->vertices.size(), 1u);
  auto loaded = gs::sim::loadMesh(p);
  ASSERT_FALSE(loaded);
  EXPECT_NE(loaded.error().message().find("no triangles"), std::string::npos);
}
