#include "gs/sim/mesh_io.h"

#include "gs/sim/ply_reader.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <bit>
#include <cctype>
#include <fstream>
#include <string>

namespace gs::sim {
namespace {

std::string lowerExtension(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// Every triangle of every mesh in the file, node transforms applied; Collada turned to z up.
protocol::Result<TriangleMesh> readWithAssimp(const std::filesystem::path& file, bool collada) {
  Assimp::Importer importer;
  // Keep only triangles: point clouds and line sets are no surface for a camera to see.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                         aiProcess_PreTransformVertices | aiProcess_SortByPType;
  const aiScene* scene = importer.ReadFile(file.string(), flags);
  if (scene == nullptr) {
    return protocol::makeError("mesh",
                               "cannot read " + file.string() + ": " + importer.GetErrorString());
  }
  // Assimp converts Collada to its own Y-up convention using the file's <up_axis> and applies
  // <unit>; turn Y-up back into the project's Z-up (x, y, z) -> (x, -z, y).
  TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if ((am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0) continue;
    const int offset = static_cast<int>(mesh.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      mesh.vertices.emplace_back(collada ? Eigen::Vector3f(p.x, -p.z, p.y)
                                         : Eigen::Vector3f(p.x, p.y, p.z));
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh.faces.emplace_back(static_cast<int>(face.mIndices[0]) + offset,
                              static_cast<int>(face.mIndices[1]) + offset,
                              static_cast<int>(face.mIndices[2]) + offset);
    }
  }
  return mesh;
}

}  // namespace

protocol::Result<TriangleMesh> loadMesh(const std::filesystem::path& file, MeshFileInfo* info) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    return protocol::makeError("mesh", "file not found: " + file.string());
  }
  const std::string ext = lowerExtension(file);
  const bool collada = ext == ".dae";
  // PLY not through Assimp: it misreads some valid binary PLY files (see ply_reader.h).
  auto read = ext == ".ply" ? readPly(file) : readWithAssimp(file, collada);
  if (!read) {
    return ext == ".ply" ? protocol::makeError("mesh", "cannot read " + read.error().message())
                         : read.error();
  }
  TriangleMesh mesh = std::move(*read);
  mesh.removeDegenerate();
  if (mesh.empty()) {
    return protocol::makeError("mesh", "no triangles in " + file.string());
  }
  if (info != nullptr) {
    info->has_units = collada;
    info->has_up_axis = collada;
  }
  return mesh;
}

protocol::Status writePly(const TriangleMesh& mesh, const std::filesystem::path& file) {
  static_assert(std::endian::native == std::endian::little, "binary PLY writer assumes LE");
  std::ofstream out(file, std::ios::binary);
  if (!out) return protocol::makeError("ply", "cannot open " + file.string() + " for writing");
  out << "ply\nformat binary_little_endian 1.0\ncomment gs sim_clients\n"
      << "element vertex " << mesh.vertices.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "element face " << mesh.faces.size() << "\n"
      << "property list uchar int vertex_indices\nend_header\n";
  for (const auto& v : mesh.vertices) {
    out.write(reinterpret_cast<const char*>(v.data()), 3 * sizeof(float));
  }
  for (const auto& f : mesh.faces) {
    const unsigned char n = 3;
    out.write(reinterpret_cast<const char*>(&n), 1);
    out.write(reinterpret_cast<const char*>(f.data()), 3 * sizeof(int));
  }
  out.flush();
  if (!out) return protocol::makeError("ply", "write failed: " + file.string());
  return std::nullopt;
}

}  // namespace gs::sim
