// Dense copy of a block plus a two-voxel apron from its 26 neighbours, so that per-voxel
// stencils (gradients, marching cubes) are plain array reads instead of hash look-ups.
#pragma once

#include "gs/mapping/tsdf_layer.h"

#include <array>

namespace gs::mapping {

class Neighborhood {
 public:
  static constexpr int kApron = 2;
  static constexpr int kSide = kBlockSide + 2 * kApron;  // local coords -2 .. 9

  Neighborhood(const TsdfLayer& layer, const BlockIndex& b) : layer_(layer) {
    const TsdfBlock* around[27];
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          around[(dx + 1) + 3 * (dy + 1) + 9 * (dz + 1)] = layer.block(b + BlockIndex(dx, dy, dz));
        }
    for (int z = -kApron; z < kBlockSide + kApron; ++z)
      for (int y = -kApron; y < kBlockSide + kApron; ++y)
        for (int x = -kApron; x < kBlockSide + kApron; ++x) {
          const int bx = (x + kBlockSide) >> kBlockShift, by = (y + kBlockSide) >> kBlockShift,
                    bz = (z + kBlockSide) >> kBlockShift;
          const TsdfBlock* blk = around[bx + 3 * by + 9 * bz];
          TsdfVoxel& dst = voxels_[index(x, y, z)];
          dst = blk == nullptr
                    ? TsdfVoxel()
                    : blk->at(x & (kBlockSide - 1), y & (kBlockSide - 1), z & (kBlockSide - 1));
        }
  }

  static int index(int x, int y, int z) {
    return (x + kApron) + kSide * ((y + kApron) + kSide * (z + kApron));
  }
  const TsdfVoxel& voxel(int x, int y, int z) const { return voxels_[index(x, y, z)]; }
  const TsdfLayer& layer() const { return layer_; }

 private:
  const TsdfLayer& layer_;
  std::array<TsdfVoxel, kSide * kSide * kSide> voxels_;
};

// Neighbour offsets: the first 6 are the faces (N6), the first 18 add the edges (N18), all 26
// add the corners (N26).
inline const std::array<Index3, 26>& neighborOffsets() {
  static const std::array<Index3, 26> offsets = [] {
    std::array<Index3, 26> o;
    int n = 0;
    for (int order = 1; order <= 3; ++order)
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            if (std::abs(dx) + std::abs(dy) + std::abs(dz) == order) o[n++] = Index3(dx, dy, dz);
    return o;
  }();
  return offsets;
}

}  // namespace gs::mapping
