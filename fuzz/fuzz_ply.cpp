// libFuzzer harness: the strict PLY reader (sim_clients ply_reader, what readPly and the mesh
// loader use for .ply). Input: the file's bytes. Small limits keep one input cheap; a mesh that
// parses must index only its own vertices.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_check.h"
#include "gs/sim/ply_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  gs::sim::PlyLimits limits;
  limits.max_header_bytes = 1 << 14;
  limits.max_polygon_vertices = 1 << 10;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  auto mesh = gs::sim::parsePly(bytes, limits);
  if (!mesh.ok()) {
    GS_FUZZ_CHECK(!mesh.error().reason.empty());
    return 0;
  }
  const auto n = static_cast<int>(mesh->vertices.size());
  for (const auto& f : mesh->faces) {
    for (int k = 0; k < 3; ++k) GS_FUZZ_CHECK(f[k] >= 0 && f[k] < n);
  }
  for (const auto& v : mesh->vertices) GS_FUZZ_CHECK(v.allFinite());
  return 0;
}
