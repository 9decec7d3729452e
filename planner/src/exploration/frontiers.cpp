#include "gs/planner/exploration/frontiers.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace gs::planner {
namespace {

struct CellSum {
  Eigen::Vector3d position_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d to_unknown_sum = Eigen::Vector3d::Zero();  // sum of unit steps into the unknown
  std::size_t voxels = 0;
};

mapping::Index3 cellOf(const Eigen::Vector3d& p_W, double cell_size) {
  return {static_cast<int>(std::floor(p_W.x() / cell_size)),
          static_cast<int>(std::floor(p_W.y() / cell_size)),
          static_cast<int>(std::floor(p_W.z() / cell_size))};
}

}  // namespace

bool surfaceSeen(const mapping::TsdfLayer& layer, const mapping::HitLayer* hits) {
  bool seen = false;
  layer.forEachBlock([&](const mapping::BlockIndex&, const mapping::TsdfBlock& block) {
    if (seen) return;
    for (const auto& v : block.voxels) {
      if (layer.stateOf(v) == mapping::VoxelState::kOccupied) {
        seen = true;
        return;
      }
    }
  });
  // The TSDF first: it stops at the first occupied voxel; the hit count visits every block.
  return seen || (hits != nullptr && hits->numObstacleVoxels() > 0);
}

std::vector<FrontierTarget> frontierTargets(const mapping::TsdfLayer& layer, const PlannerMap& view,
                                            double clearance, const FrontierConfig& config) {
  const Aabb& bounds = view.bounds();
  const double cell_size = std::max(config.cell_size, layer.voxelSize());
  static const mapping::Index3 kSteps[6] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                            {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  // Ordered by cell so that the targets, and the sums in each cell, do not depend on the hash
  // table's order: blocks are visited sorted too.
  std::map<mapping::Index3, CellSum, mapping::Index3Less> cells;
  for (const mapping::BlockIndex& b : layer.blockIndices()) {
    const mapping::TsdfBlock* block = layer.block(b);
    for (int z = 0; z < mapping::kBlockSide; ++z)
      for (int y = 0; y < mapping::kBlockSide; ++y)
        for (int x = 0; x < mapping::kBlockSide; ++x) {
          if (layer.stateOf(block->at(x, y, z)) != mapping::VoxelState::kEmpty) continue;
          const mapping::GlobalVoxelIndex v = mapping::TsdfLayer::globalOf(b, x, y, z);
          const Eigen::Vector3d c = layer.voxelCenter(v);
          if (!bounds.contains(c)) continue;
          Eigen::Vector3d to_unknown = Eigen::Vector3d::Zero();
          bool frontier = false;
          for (const auto& s : kSteps) {
            const mapping::GlobalVoxelIndex n = v + s;
            if (!bounds.contains(layer.voxelCenter(n))) continue;
            if (layer.state(n) != mapping::VoxelState::kUnknown) continue;
            frontier = true;
            to_unknown += s.cast<double>();
          }
          if (!frontier) continue;
          CellSum& sum = cells[cellOf(c, cell_size)];
          sum.position_sum += c;
          sum.to_unknown_sum += to_unknown;
          ++sum.voxels;
        }
  }

  std::vector<FrontierTarget> out;
  for (const auto& [cell, sum] : cells) {
    if (sum.voxels < config.min_voxels) continue;
    const Eigen::Vector3d centre = sum.position_sum / static_cast<double>(sum.voxels);
    Eigen::Vector3d dir = sum.to_unknown_sum;
    // Opposite frontiers in one cell cancel out; then any direction serves as well as another.
    if (dir.norm() < 1e-9) dir = Eigen::Vector3d::UnitX();
    dir.normalize();
    Eigen::Vector3d horizontal(dir.x(), dir.y(), 0.0);
    const double yaw = horizontal.norm() > 0.3 ? std::atan2(dir.y(), dir.x()) : 0.0;
    for (double s = clearance + 0.5 * layer.voxelSize(); s <= config.max_standoff + 1e-9;
         s += config.standoff_step) {
      const Eigen::Vector3d p = centre - s * dir;
      if (!view.isPoseFree(p)) continue;
      out.push_back({{p, yaw}, cell, sum.voxels});
      break;
    }
  }
  return out;
}

}  // namespace gs::planner
