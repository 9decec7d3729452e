#include "gs/planner/map_view.h"

#include "gs/mapping/ray_cast.h"

#include <algorithm>
#include <cmath>

namespace gs::planner {

bool isSegmentFree(const PlannerMap& map, const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W) {
  if (!isFinite(a_W) || !isFinite(b_W)) return false;
  const double length = (b_W - a_W).norm();
  const double step = map.motionResolution();
  const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    if (!map.isPoseFree(a_W + t * (b_W - a_W))) return false;
  }
  return true;
}

LayerMapView::LayerMapView(const mapping::TsdfLayer* layer, const mapping::CollisionMap* collision,
                           const Config& config, const mapping::CollisionMap* surface,
                           const mapping::HitLayer* hits)
    : layer_(layer), collision_(collision), config_(config), surface_(surface), hits_(hits) {}

template <typename F>
void LayerMapView::forSeenSurfaceNear(const Eigen::Vector3d& p_W, double max_m, F&& f) const {
  const double v = layer_->voxelSize();
  const mapping::GlobalVoxelIndex c = layer_->voxelIndexOf(p_W);
  const int n = static_cast<int>(std::ceil(max_m / v)) + 1;
  mapping::BlockIndex cached_index(0, 0, 0);
  const mapping::TsdfBlock* cached = nullptr;
  const mapping::HitBlock* cached_hits = nullptr;
  bool have_cache = false;
  for (int dz = -n; dz <= n; ++dz)
    for (int dy = -n; dy <= n; ++dy)
      for (int dx = -n; dx <= n; ++dx) {
        const mapping::GlobalVoxelIndex g = c + mapping::Index3(dx, dy, dz);
        const double d = (layer_->voxelCenter(g) - p_W).norm();
        if (d >= max_m) continue;
        const mapping::BlockIndex b = mapping::TsdfLayer::blockOf(g);
        if (!have_cache || b != cached_index) {
          cached_index = b;
          cached = layer_->block(b);
          cached_hits = hits_ != nullptr ? hits_->block(b) : nullptr;
          have_cache = true;
        }
        const mapping::Index3 l = mapping::TsdfLayer::localOf(g);
        const auto i =
            static_cast<std::size_t>(mapping::TsdfBlock::linearIndex(l.x(), l.y(), l.z()));
        const bool seen = (cached != nullptr &&
                           layer_->stateOf(cached->voxels[i]) == mapping::VoxelState::kOccupied) ||
                          (cached_hits != nullptr && hits_->isObstacle(cached_hits->voxels[i]));
        if (seen && !f(d)) return;
      }
}

bool LayerMapView::isClearOfSeenSurface(const Eigen::Vector3d& p_W, double radius) const {
  if (!isFinite(p_W)) return false;
  if (!(radius > 0.0)) return true;
  bool clear = true;
  forSeenSurfaceNear(p_W, radius, [&](double) { return clear = false; });
  return clear;
}

double LayerMapView::seenSurfaceDistance(const Eigen::Vector3d& p_W, double max_m) const {
  if (!isFinite(p_W)) return 0.0;
  double best = max_m;
  forSeenSurfaceNear(p_W, max_m, [&](double d) {
    best = std::min(best, d);
    return true;
  });
  return best;
}

double LayerMapView::changeReach() const {
  const double r = config_.collision_radius;
  const double r_unknown = config_.unknown_clearance < 0.0 ? r : config_.unknown_clearance;
  return std::max(r, r_unknown) + 2.0 * layer_->voxelSize();
}

Aabb LayerMapView::observedBounds() const {
  Aabb out;
  if (layer_->numBlocks() == 0) {  // nothing observed: an empty box at the bounds' corner
    out.min = out.max = config_.bounds.min;
    return out;
  }
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i hi = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
  layer_->forEachBlock([&](const mapping::BlockIndex& b, const auto&) {
    lo = lo.cwiseMin(b);
    hi = hi.cwiseMax(b);
  });
  const double s = layer_->blockSize();
  out.min = (lo.cast<double>() * s).cwiseMax(config_.bounds.min);
  out.max = ((hi.cast<double>() + Eigen::Vector3d::Ones()) * s).cwiseMin(config_.bounds.max);
  out.max = out.max.cwiseMax(out.min);
  return out;
}

bool LayerMapView::isPoseFree(const Eigen::Vector3d& p_W) const {
  if (!isFinite(p_W)) return false;
  if (!config_.bounds.contains(p_W)) return false;
  if (p_W.z() < config_.min_altitude) return false;
  const double r = config_.collision_radius;
  const double r_unknown = config_.unknown_clearance < 0.0 ? r : config_.unknown_clearance;
  if (surface_ == nullptr || r_unknown >= r) return collision_->isSphereFree(p_W, r);
  if (!surface_->isSphereFree(p_W, r)) return false;
  return r_unknown <= 0.0 || collision_->isSphereFree(p_W, r_unknown);
}

bool LayerMapView::isLineOfSightClear(const Eigen::Vector3d& from_W,
                                      const mapping::GlobalVoxelIndex& target) const {
  if (!isFinite(from_W)) return false;
  const double r = layer_->voxelSize();
  const Eigen::Vector3d to_W = layer_->voxelCenter(target);
  // Cache the last block: consecutive voxels of a ray mostly share a block, which saves one
  // hash look-up per voxel.
  mapping::BlockIndex cached_index(0, 0, 0);
  const mapping::TsdfBlock* cached = nullptr;
  bool have_cache = false;
  bool clear = true;
  mapping::traverseGrid(from_W, to_W, r, [&](const mapping::Index3& v, double, double) {
    if (v == target) return false;
    const mapping::BlockIndex b = mapping::TsdfLayer::blockOf(v);
    if (!have_cache || b != cached_index) {
      cached_index = b;
      cached = layer_->block(b);
      have_cache = true;
    }
    if (cached == nullptr) return true;  // never observed: unknown, transparent
    const mapping::Index3 l = mapping::TsdfLayer::localOf(v);
    if (layer_->stateOf(cached->at(l.x(), l.y(), l.z())) == mapping::VoxelState::kOccupied) {
      clear = false;
      return false;
    }
    return true;
  });
  return clear;
}

}  // namespace gs::planner
