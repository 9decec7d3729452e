#include "gs/mapping/mesh_layer.h"

#include "marching_cubes_table.h"
#include "neighborhood.h"

#include <algorithm>
#include <array>
#include <bit>
#include <fstream>
#include <ostream>
#include <set>

namespace gs::mapping {
namespace {

// Global id of the grid edge starting at voxel g along axis (20 bits per coordinate).
std::uint64_t edgeKey(const GlobalVoxelIndex& g, int axis) {
  constexpr std::int64_t kOff = std::int64_t{1} << 19;
  constexpr std::uint64_t kMask = (std::uint64_t{1} << 20) - 1;
  return (static_cast<std::uint64_t>(g.x() + kOff) & kMask) |
         ((static_cast<std::uint64_t>(g.y() + kOff) & kMask) << 20) |
         ((static_cast<std::uint64_t>(g.z() + kOff) & kMask) << 40) |
         (static_cast<std::uint64_t>(axis) << 60);
}

Eigen::Vector3f gradient(const Neighborhood& nb, int x, int y, int z) {
  Eigen::Vector3f g = Eigen::Vector3f::Zero();
  const int p[3] = {x, y, z};
  for (int a = 0; a < 3; ++a) {
    int lo[3] = {p[0], p[1], p[2]}, hi[3] = {p[0], p[1], p[2]};
    --lo[a];
    ++hi[a];
    const TsdfVoxel& c = nb.voxel(p[0], p[1], p[2]);
    const TsdfVoxel& l = nb.voxel(lo[0], lo[1], lo[2]);
    const TsdfVoxel& h = nb.voxel(hi[0], hi[1], hi[2]);
    if (l.weight > 0.0f && h.weight > 0.0f) {
      g[a] = 0.5f * (h.distance - l.distance);
    } else if (h.weight > 0.0f) {
      g[a] = h.distance - c.distance;
    } else if (l.weight > 0.0f) {
      g[a] = c.distance - l.distance;
    }
  }
  return g;
}

}  // namespace

MeshLayer::MeshLayer(const TsdfLayer* layer, const Config& config)
    : layer_(layer), config_(config) {}

void MeshLayer::meshBlock(const BlockIndex& b) {
  // Most re-meshed blocks (neighbours of a change) hold no zero crossing. Row masks over the
  // cube corners (local 0 .. 8, x along the bits) find the cubes that can produce triangles,
  // all 8 corners weighted and mixed signs, before the stencil copy is built.
  constexpr int kC = kBlockSide + 1;
  std::uint16_t wrow[kC][kC], nrow[kC][kC];  // [z][y]: weighted corners, phi < 0 corners
  {
    const TsdfBlock* around[8];
    for (int i = 0; i < 8; ++i) {
      around[i] = layer_->block(b + BlockIndex(i & 1, (i >> 1) & 1, (i >> 2) & 1));
    }
    const float min_w = config_.min_corner_weight;
    for (int z = 0; z < kC; ++z)
      for (int y = 0; y < kC; ++y) {
        std::uint16_t w = 0, n = 0;
        const int byz = 2 * (y >> kBlockShift) + 4 * (z >> kBlockShift);
        for (int x = 0; x < kC; ++x) {
          const TsdfBlock* blk = around[(x >> kBlockShift) + byz];
          if (blk == nullptr) continue;  // zero voxels: weight 0 fails the corner test
          const TsdfVoxel& vox =
              blk->at(x & (kBlockSide - 1), y & (kBlockSide - 1), z & (kBlockSide - 1));
          const auto bit = static_cast<std::uint16_t>(1u << x);
          if (vox.weight >= min_w && vox.weight > 0.0f) w |= bit;
          if (vox.distance < 0.0f) n |= bit;
        }
        wrow[z][y] = w;
        nrow[z][y] = n;
      }
  }
  std::uint8_t candidates[kBlockSide][kBlockSide];
  bool any = false;
  for (int z = 0; z < kBlockSide; ++z)
    for (int y = 0; y < kBlockSide; ++y) {
      const unsigned w4 = wrow[z][y] & wrow[z][y + 1] & wrow[z + 1][y] & wrow[z + 1][y + 1];
      const unsigned n_or = nrow[z][y] | nrow[z][y + 1] | nrow[z + 1][y] | nrow[z + 1][y + 1];
      const unsigned n_and = nrow[z][y] & nrow[z][y + 1] & nrow[z + 1][y] & nrow[z + 1][y + 1];
      const unsigned c = (w4 & (w4 >> 1)) & (n_or | (n_or >> 1)) & ~(n_and & (n_and >> 1));
      candidates[z][y] = static_cast<std::uint8_t>(c & 0xFFu);
      any |= candidates[z][y] != 0;
    }
  if (!any) {
    blocks_.erase(b);
    return;
  }

  const Neighborhood nb(*layer_, b);
  const auto& table = mc::table();
  const float v = static_cast<float>(layer_->voxelSize());
  BlockMesh mesh;
  constexpr int kE = kBlockSide + 1;
  std::array<int, kE * kE * kE * 3> local_vertex;
  local_vertex.fill(-1);

  for (int z = 0; z < kBlockSide; ++z)
    for (int y = 0; y < kBlockSide; ++y)
      for (unsigned cand = candidates[z][y]; cand != 0; cand &= cand - 1) {
        const int x = std::countr_zero(cand);
        int mask = 0;
        bool weighted = true;
        for (int c = 0; c < 8 && weighted; ++c) {
          const TsdfVoxel& vox = nb.voxel(x + (c & 1), y + ((c >> 1) & 1), z + ((c >> 2) & 1));
          weighted = vox.weight >= config_.min_corner_weight && vox.weight > 0.0f;
          if (vox.distance < 0.0f) mask |= 1 << c;
        }
        if (!weighted || mask == 0 || mask == 255) continue;
        const auto& tris = table[static_cast<std::size_t>(mask)].triangles;
        for (const auto& tri : tris) {
          std::array<std::uint32_t, 3> out;
          for (int k = 0; k < 3; ++k) {
            const int e = tri[static_cast<std::size_t>(k)];
            const int axis = mc::edgeAxis(e), s = mc::edgeStart(e);
            const int sx = x + (s & 1), sy = y + ((s >> 1) & 1), sz = z + ((s >> 2) & 1);
            const int slot = ((sx * kE + sy) * kE + sz) * 3 + axis;
            if (local_vertex[static_cast<std::size_t>(slot)] < 0) {
              int ex = sx, ey = sy, ez = sz;
              (axis == 0 ? ex : axis == 1 ? ey : ez) += 1;
              const TsdfVoxel& a = nb.voxel(sx, sy, sz);
              const TsdfVoxel& bb = nb.voxel(ex, ey, ez);
              const float t = a.distance / (a.distance - bb.distance);
              const GlobalVoxelIndex g = TsdfLayer::globalOf(b, sx, sy, sz);
              Eigen::Vector3f p = (g.cast<float>().array() + 0.5f).matrix() * v;
              p[axis] += t * v;
              Eigen::Vector3f n =
                  (1.0f - t) * gradient(nb, sx, sy, sz) + t * gradient(nb, ex, ey, ez);
              const float norm = n.norm();
              n = norm > 0.0f ? Eigen::Vector3f(n / norm) : Eigen::Vector3f::UnitZ();
              local_vertex[static_cast<std::size_t>(slot)] = static_cast<int>(mesh.vertices.size());
              mesh.vertices.push_back(p);
              mesh.normals.push_back(n);
              mesh.vertex_keys.push_back(edgeKey(g, axis));
            }
            out[static_cast<std::size_t>(k)] =
                static_cast<std::uint32_t>(local_vertex[static_cast<std::size_t>(slot)]);
          }
          if (out[0] == out[1] || out[1] == out[2] || out[0] == out[2]) continue;
          mesh.triangles.push_back(out);  // table winding: face normal towards phi > 0
        }
      }
  if (mesh.triangles.empty()) {
    blocks_.erase(b);
  } else {
    blocks_[b] = std::move(mesh);
  }
}

void MeshLayer::update(std::span<const BlockIndex> changed_blocks) {
  std::set<BlockIndex, Index3Less> todo;
  for (const BlockIndex& b : changed_blocks)
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) todo.insert(b + BlockIndex(dx, dy, dz));
  for (const BlockIndex& b : todo) {
    if (layer_->block(b) == nullptr) {
      blocks_.erase(b);
    } else {
      meshBlock(b);
    }
  }
}

void MeshLayer::recomputeAll() {
  blocks_.clear();
  for (const BlockIndex& b : layer_->blockIndices()) meshBlock(b);
}

Mesh MeshLayer::extract() const {
  std::vector<BlockIndex> order;
  order.reserve(blocks_.size());
  for (const auto& entry : blocks_) order.push_back(entry.first);
  std::sort(order.begin(), order.end(), Index3Less());
  Mesh out;
  std::unordered_map<std::uint64_t, std::uint32_t> welded;
  std::vector<std::uint32_t> remap;
  for (const BlockIndex& b : order) {
    const BlockMesh& m = blocks_.at(b);
    remap.resize(m.vertices.size());
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      const auto [it, inserted] =
          welded.emplace(m.vertex_keys[i], static_cast<std::uint32_t>(out.vertices.size()));
      if (inserted) {
        out.vertices.push_back(m.vertices[i]);
        out.normals.push_back(m.normals[i]);
      }
      remap[i] = it->second;
    }
    for (const auto& t : m.triangles)
      out.triangles.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
  }
  return out;
}

Status writePly(const Mesh& mesh, std::ostream& out) {
  out << "ply\nformat binary_little_endian 1.0\ncomment gs_mapping TSDF mesh\n"
      << "element vertex " << mesh.vertices.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float nx\nproperty float ny\nproperty float nz\n"
      << "element face " << mesh.triangles.size() << "\n"
      << "property list uchar int vertex_indices\nend_header\n";
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    float buf[6] = {mesh.vertices[i].x(), mesh.vertices[i].y(), mesh.vertices[i].z(),
                    mesh.normals[i].x(),  mesh.normals[i].y(),  mesh.normals[i].z()};
    out.write(reinterpret_cast<const char*>(buf), sizeof(buf));
  }
  for (const auto& t : mesh.triangles) {
    const unsigned char n = 3;
    out.write(reinterpret_cast<const char*>(&n), 1);
    const std::int32_t idx[3] = {static_cast<std::int32_t>(t[0]), static_cast<std::int32_t>(t[1]),
                                 static_cast<std::int32_t>(t[2])};
    out.write(reinterpret_cast<const char*>(idx), sizeof(idx));
  }
  if (!out) return Status::error(ErrorCode::kIo, "ply: write failed");
  return Status::success();
}

Status writePly(const Mesh& mesh, const std::string& path) {
  std::ofstream f(path, std::ios::binary);
  if (!f) return Status::error(ErrorCode::kIo, "ply: cannot open " + path);
  return writePly(mesh, f);
}

}  // namespace gs::mapping
