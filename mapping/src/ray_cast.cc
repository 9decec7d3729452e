#include "gs/mapping/ray_cast.h"

namespace gs::mapping {

RayHit castRay(const TsdfLayer& layer, const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
               const RayCastOptions& options) {
  RayHit hit;
  BlockIndex cached_index(0, 0, 0);
  const TsdfBlock* cached = nullptr;
  bool have_cache = false;
  traverseGrid(from_W, to_W, layer.voxelSize(), [&](const Index3& v, double t_enter, double) {
    const BlockIndex b = TsdfLayer::blockOf(v);
    if (!have_cache || b != cached_index) {
      cached = layer.block(b);
      cached_index = b;
      have_cache = true;
    }
    VoxelState s = VoxelState::kUnknown;
    if (cached != nullptr) {
      const Index3 l = TsdfLayer::localOf(v);
      s = layer.stateOf(cached->at(l.x(), l.y(), l.z()));
    }
    if (s == VoxelState::kOccupied || (options.stop_at_unknown && s == VoxelState::kUnknown)) {
      hit.hit = true;
      hit.voxel = v;
      hit.distance = t_enter;
      hit.state = s;
      return false;
    }
    return true;
  });
  return hit;
}

}  // namespace gs::mapping
