#pragma once
// PLY reading without Assimp. Assimp 5.2.5 (Debian 12) misreads a valid binary PLY whose
// first data byte, the one after `end_header\n`, is 0x0A: it returns all-zero vertices and
// empty faces, or aborts in its triangulation step (an ai_assert). That is one of our mesh
// files in 256; a sweep run was lost to it. Our meshes are binary PLY and cross process
// boundaries (gsd -> mission run, gs-eval), so they are parsed here, strictly. PCL's reader
// would do too, but would bring PCL into gs_sim, which uav-sim links.

#include <cstdint>
#include <filesystem>
#include <string_view>

#include "gs/protocol/result.h"
#include "gs/sim/triangle_mesh.h"

namespace gs::sim {

struct PlyLimits {
  std::size_t max_header_bytes = 1 << 20;
  std::uintmax_t max_file_bytes = std::uintmax_t{4} << 30;
  std::int64_t max_polygon_vertices = 1 << 16;
};

// Parses a whole PLY file held in `bytes` (ascii, binary_little_endian or binary_big_endian
// 1.0): x, y, z of the `vertex` element (any numeric type; other properties skipped) and the
// `vertex_indices` / `vertex_index` list of the `face` element, polygons fan-triangulated,
// points and lines dropped; other elements skipped. Vertices with identical positions are
// merged (as Assimp's JoinIdenticalVertices did). Errors name the element, record and
// property: a truncated file, an index out of range, a non-finite coordinate.
protocol::Result<TriangleMesh> parsePly(std::string_view bytes, const PlyLimits& limits = {});

// Reads `file` (at most limits.max_file_bytes) and parses it; errors name the file.
protocol::Result<TriangleMesh> readPly(const std::filesystem::path& file,
                                       const PlyLimits& limits = {});

}  // namespace gs::sim
