// Hand-built voxel grids for ISE / collision tests: set voxel states directly in a layer.
#pragma once

#include "gs/mapping/tsdf_layer.h"

namespace gs::mapping::testing {

inline void setState(TsdfLayer* layer, const GlobalVoxelIndex& v, VoxelState s) {
  TsdfBlock& b = layer->allocateBlock(TsdfLayer::blockOf(v));
  const Index3 l = TsdfLayer::localOf(v);
  TsdfVoxel& vox = b.at(l.x(), l.y(), l.z());
  const float w = layer->config().w_th;
  switch (s) {
    case VoxelState::kUnknown:
      vox = {0.0f, 0.0f};
      break;
    case VoxelState::kOccupied:
      vox = {-0.5f * static_cast<float>(layer->voxelSize()), 2.0f * w};
      break;
    case VoxelState::kEmpty:
      vox = {0.5f * static_cast<float>(layer->voxelSize()), 2.0f * w};
      break;
  }
}

// Fills the box [lo, hi] (inclusive) with state s.
inline void fill(TsdfLayer* layer, const Index3& lo, const Index3& hi, VoxelState s) {
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) setState(layer, {x, y, z}, s);
}

}  // namespace gs::mapping::testing
