#pragma once
// Mesh files: reading PLY (our own strict reader, ply_reader.h) and any other format Assimp
// knows (OBJ, STL, Collada DAE, ...), and writing binary PLY. Assimp stays out of this header.

#include <filesystem>

#include "gs/protocol/result.h"
#include "gs/sim/triangle_mesh.h"

namespace gs::sim {

struct MeshFileInfo {
  bool has_units = false;    // the file declared its unit (Collada <unit>), already applied
  bool has_up_axis = false;  // the file declared its up axis (Collada <up_axis>), already applied
};

// Loads every triangle of every mesh in the file with node transforms applied. Points and
// lines are ignored. Collada files declare their unit and up axis: both are honoured, so the
// result is in metres with z up and `info` says so; other formats come back as stored.
protocol::Result<TriangleMesh> loadMesh(const std::filesystem::path& file,
                                        MeshFileInfo* info = nullptr);

// Binary little-endian PLY with float x,y,z vertices and int vertex_indices faces.
protocol::Status writePly(const TriangleMesh& mesh, const std::filesystem::path& file);

}  // namespace gs::sim
