// TsdfLayer: the truncated signed distance map (paper IV-A), voxels stored in hashed 8³ blocks
// allocated only where something was observed. Voxel states follow the paper: unknown when
// w < W_th, otherwise occupied (phi <= 0) or empty (phi > 0).
#pragma once

#include "gs/mapping/types.h"

#include <array>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

namespace gs::mapping {

inline constexpr int kBlockSide = 8;   // voxels per block edge
inline constexpr int kBlockShift = 3;  // log2(kBlockSide)
inline constexpr int kVoxelsPerBlock = kBlockSide * kBlockSide * kBlockSide;

struct TsdfVoxel {
  float distance = 0.0f;  // phi, metres, clipped to ±truncation
  float weight = 0.0f;    // w, sum of 1/z² increments, capped at Config::max_weight
};

enum class VoxelState : std::uint8_t { kUnknown = 0, kOccupied = 1, kEmpty = 2 };

struct TsdfBlock {
  std::array<TsdfVoxel, kVoxelsPerBlock> voxels{};

  static int linearIndex(int x, int y, int z) { return x + kBlockSide * (y + kBlockSide * z); }
  TsdfVoxel& at(int x, int y, int z) { return voxels[linearIndex(x, y, z)]; }
  const TsdfVoxel& at(int x, int y, int z) const { return voxels[linearIndex(x, y, z)]; }
};

struct TsdfLayerConfig {
  double voxel_size = 0.3;    // r_v [m] (Table I: 0.3 scenario 1, 0.15 scenario 2)
  int truncation_voxels = 4;  // truncation band tau = truncation_voxels * r_v
  float max_weight = 1.0e4f;  // weights saturate here so old data can still be revised
  float w_th = 0.3f;          // W_th: a voxel is known when w >= W_th (Table I)
  Aabb bounds;                // mission bounds; nothing outside is ever an ISE
};

class TsdfLayer {
 public:
  using Config = TsdfLayerConfig;

  explicit TsdfLayer(const Config& config = Config());
  TsdfLayer(TsdfLayer&&) noexcept = default;
  TsdfLayer& operator=(TsdfLayer&&) noexcept = default;
  TsdfLayer(const TsdfLayer&) = delete;
  TsdfLayer& operator=(const TsdfLayer&) = delete;
  TsdfLayer clone() const;  // deep copy (e.g. a snapshot for the planner)

  const Config& config() const { return config_; }
  double voxelSize() const { return config_.voxel_size; }
  double blockSize() const { return config_.voxel_size * kBlockSide; }
  double truncation() const { return config_.voxel_size * config_.truncation_voxels; }

  // Index arithmetic (floor semantics, valid for negative coordinates).
  GlobalVoxelIndex voxelIndexOf(const Eigen::Vector3d& p_W) const;
  Eigen::Vector3d voxelCenter(const GlobalVoxelIndex& v) const;
  static BlockIndex blockOf(const GlobalVoxelIndex& v) {
    return {v.x() >> kBlockShift, v.y() >> kBlockShift, v.z() >> kBlockShift};
  }
  static Index3 localOf(const GlobalVoxelIndex& v) {
    return {v.x() & (kBlockSide - 1), v.y() & (kBlockSide - 1), v.z() & (kBlockSide - 1)};
  }
  static GlobalVoxelIndex globalOf(const BlockIndex& b, int x, int y, int z) {
    return {b.x() * kBlockSide + x, b.y() * kBlockSide + y, b.z() * kBlockSide + z};
  }

  // Blocks. block() returns nullptr for never-observed (all-unknown) blocks.
  const TsdfBlock* block(const BlockIndex& b) const;
  TsdfBlock* mutableBlock(const BlockIndex& b);
  TsdfBlock& allocateBlock(const BlockIndex& b);  // zero-initialised if new
  bool removeBlock(const BlockIndex& b);
  std::size_t numBlocks() const { return blocks_.size(); }
  std::vector<BlockIndex> blockIndices() const;  // sorted by Index3Less
  void clear() { blocks_.clear(); }

  // Voxels. voxel() returns nullptr in unallocated blocks.
  const TsdfVoxel* voxel(const GlobalVoxelIndex& v) const;
  VoxelState state(const GlobalVoxelIndex& v) const;
  VoxelState stateOf(const TsdfVoxel& voxel) const {
    if (voxel.weight < config_.w_th) return VoxelState::kUnknown;
    return voxel.distance <= 0.0f ? VoxelState::kOccupied : VoxelState::kEmpty;
  }
  bool isKnown(const TsdfVoxel& voxel) const { return voxel.weight >= config_.w_th; }

  // 64-bit FNV-1a over the config and every block in sorted order: equal layers give equal
  // checksums independent of hash-table order (used by determinism and refusal tests).
  std::uint64_t checksum() const;
  std::size_t memoryBytes() const;  // blocks plus an estimate of the hash table overhead

  template <typename F>  // F(const BlockIndex&, const TsdfBlock&), unspecified order
  void forEachBlock(F&& f) const {
    for (const auto& [index, block] : blocks_) f(index, *block);
  }

 private:
  Config config_;
  std::unordered_map<BlockIndex, std::unique_ptr<TsdfBlock>, Index3Hash> blocks_;
};

}  // namespace gs::mapping
