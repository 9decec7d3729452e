// MeshLayer: marching cubes on the TSDF zero crossing, kept per block and re-extracted only
// for blocks near a change. A vertex is identified by the grid edge it lies on, so vertices on
// block borders are computed identically by every block and welded on extraction. Normals are
// the normalised TSDF gradient (central differences) interpolated along the edge.
#pragma once

#include "gs/mapping/tsdf_layer.h"
#include "gs/mapping/types.h"

#include <array>
#include <cstdint>
#include <iosfwd>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

namespace gs::mapping {

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;  // world frame [m]
  std::vector<Eigen::Vector3f> normals;   // unit, pointing to free space (phi increasing)
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

struct MeshLayerConfig {
  float min_corner_weight = 0.3f;  // a cube is meshed only if all 8 corners reach this weight
};

class MeshLayer {
 public:
  using Config = MeshLayerConfig;

  MeshLayer(const TsdfLayer* layer, const Config& config = Config());  // layer not owned

  // Re-meshes every cube whose 8 corners or gradient stencil touch a changed block.
  void update(std::span<const BlockIndex> changed_blocks);
  void recomputeAll();

  Mesh extract() const;  // welded mesh of every block, deterministic order
  std::size_t numMeshBlocks() const { return blocks_.size(); }

 private:
  struct BlockMesh {
    std::vector<std::uint64_t> vertex_keys;  // grid edge id of each vertex
    std::vector<Eigen::Vector3f> vertices;
    std::vector<Eigen::Vector3f> normals;
    std::vector<std::array<std::uint32_t, 3>> triangles;  // indices into this block's vertices
  };
  void meshBlock(const BlockIndex& b);

  const TsdfLayer* layer_;
  Config config_;
  std::unordered_map<BlockIndex, BlockMesh, Index3Hash> blocks_;
};

// Binary little-endian PLY: float x y z nx ny nz per vertex, uchar/int32 face lists.
Status writePly(const Mesh& mesh, std::ostream& out);
Status writePly(const Mesh& mesh, const std::string& path);

}  // namespace gs::mapping
