// Test helper: TSDF layers built voxel by voxel from a state function, with the derived
// collision map, ISE set and the planner's LayerMapView over them.
#pragma once

#include "gs/mapping/collision_map.h"
#include "gs/mapping/ise.h"
#include "gs/mapping/tsdf_layer.h"
#include "gs/planner/map_view.h"
#include "gs/planner/round.h"

#include <functional>
#include <memory>
#include <vector>

namespace gs::planner::test {

using mapping::VoxelState;

struct TestWorld {
  std::unique_ptr<mapping::TsdfLayer> layer;
  std::unique_ptr<mapping::CollisionMap> collision;
  std::unique_ptr<LayerMapView> view;
  std::vector<IseInput> ises;

  // Every voxel centre within `radius` of p is known empty (dense, exact check).
  bool sphereEmpty(const Eigen::Vector3d& p, double radius) const {
    const double r = layer->voxelSize();
    const mapping::GlobalVoxelIndex lo =
        layer->voxelIndexOf(p - Eigen::Vector3d::Constant(radius + r));
    const mapping::GlobalVoxelIndex hi =
        layer->voxelIndexOf(p + Eigen::Vector3d::Constant(radius + r));
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const mapping::GlobalVoxelIndex v(x, y, z);
          if ((layer->voxelCenter(v) - p).norm() > radius) continue;
          if (layer->state(v) != VoxelState::kEmpty) return false;
        }
    return true;
  }
};

// Fills voxels [lo, hi) (global indices) with state(centre); voxels outside stay unknown
// (unallocated). Bounds of the layer, the view and the ISE set are `bounds`.
inline TestWorld makeWorld(double voxel, const Aabb& bounds, const mapping::Index3& lo,
                           const mapping::Index3& hi,
                           const std::function<VoxelState(const Eigen::Vector3d&)>& state,
                           double collision_radius = 1.0, double min_altitude = 0.5) {
  TestWorld w;
  mapping::TsdfLayer::Config lc;
  lc.voxel_size = voxel;
  lc.bounds = bounds;
  w.layer = std::make_unique<mapping::TsdfLayer>(lc);
  for (int z = lo.z(); z < hi.z(); ++z)
    for (int y = lo.y(); y < hi.y(); ++y)
      for (int x = lo.x(); x < hi.x(); ++x) {
        const mapping::GlobalVoxelIndex v(x, y, z);
        const VoxelState s = state(w.layer->voxelCenter(v));
        if (s == VoxelState::kUnknown) continue;
        mapping::TsdfBlock& b = w.layer->allocateBlock(mapping::TsdfLayer::blockOf(v));
        const mapping::Index3 l = mapping::TsdfLayer::localOf(v);
        mapping::TsdfVoxel& vox = b.at(l.x(), l.y(), l.z());
        vox.weight = 1.0f;
        vox.distance = s == VoxelState::kOccupied ? -0.5f * float(voxel) : float(2 * voxel);
      }
  w.collision = std::make_unique<mapping::CollisionMap>(w.layer.get());
  w.collision->recomputeAll();
  LayerMapView::Config vc;
  vc.collision_radius = collision_radius;
  vc.min_altitude = min_altitude;
  vc.bounds = bounds;
  w.view = std::make_unique<LayerMapView>(w.layer.get(), w.collision.get(), vc);
  mapping::IseTracker tracker(w.layer.get());
  tracker.recomputeAll();
  const std::vector<mapping::GlobalVoxelIndex> voxels = tracker.ises();
  w.ises = makeIseInputs(*w.layer, voxels);
  return w;
}

inline Aabb box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Aabb b;
  b.min = lo;
  b.max = hi;
  return b;
}

}  // namespace gs::planner::test
