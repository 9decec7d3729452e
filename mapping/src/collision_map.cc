#include "gs/mapping/collision_map.h"

#include "parallel.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <set>
#include <vector>

namespace gs::mapping {
namespace {

constexpr double kInf = 1e20;

// 1-D squared distance transform of sampled function f (Felzenszwalb & Huttenlocher 2012).
void edt1d(const double* f, int n, double* d, int* v, double* z) {
  constexpr double kHuge = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -kHuge;
  z[1] = kHuge;
  for (int q = 1; q < n; ++q) {
    auto meet = [&](int p) {
      return ((f[q] + static_cast<double>(q) * q) - (f[p] + static_cast<double>(p) * p)) /
             (2.0 * (q - p));
    };
    double s = meet(v[k]);
    while (s <= z[k]) {  // z[0] = -inf stops the loop at k = 0
      --k;
      s = meet(v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kHuge;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

CollisionMap::CollisionMap(const TsdfLayer* layer, const Config& config, const HitLayer* hits)
    : layer_(layer), hits_(hits), config_(config) {}

void CollisionMap::update(std::span<const BlockIndex> changed_blocks) {
  const int kb = static_cast<int>(std::ceil(config_.max_distance / layer_->blockSize()));
  std::set<BlockIndex, Index3Less> dirty;
  for (const BlockIndex& b : changed_blocks)
    for (int dz = -kb; dz <= kb; ++dz)
      for (int dy = -kb; dy <= kb; ++dy)
        for (int dx = -kb; dx <= kb; ++dx) dirty.insert(b + BlockIndex(dx, dy, dz));
  const std::vector<BlockIndex> list(dirty.begin(), dirty.end());
  recompute(list);
}

void CollisionMap::recomputeAll() {
  blocks_.clear();
  std::vector<BlockIndex> all = layer_->blockIndices();
  if (hits_ != nullptr) {
    const std::vector<BlockIndex> hit_blocks = hits_->blockIndices();
    std::vector<BlockIndex> merged;
    std::set_union(all.begin(), all.end(), hit_blocks.begin(), hit_blocks.end(),
                   std::back_inserter(merged), Index3Less());
    all = std::move(merged);
  }
  // Optimistic, the blocks around the observed ones may lie near an occupied voxel too.
  if (config_.unknown_is_obstacle) {
    recompute(all);
  } else {
    update(all);
  }
}

void CollisionMap::recompute(std::span<const BlockIndex> dirty) {
  if (dirty.empty()) return;
  Index3 bmin = dirty[0], bmax = dirty[0];
  for (const BlockIndex& b : dirty) {
    bmin = bmin.cwiseMin(b);
    bmax = bmax.cwiseMax(b);
  }
  const double v = layer_->voxelSize();
  const int margin = static_cast<int>(std::ceil(config_.max_distance / v)) + 1;
  const Index3 vmin = bmin * kBlockSide - Index3::Constant(margin);
  const Index3 size = (bmax - bmin + Index3::Ones()) * kBlockSide + Index3::Constant(2 * margin);
  const double cells = static_cast<double>(size.x()) * size.y() * size.z();
  // Far-apart changes (several UAVs) would make one box huge: split along the longest axis.
  if (cells > 8.0e6 && dirty.size() > 1) {
    int axis = 0;
    const Index3 ext = bmax - bmin;
    if (ext.y() > ext[axis]) axis = 1;
    if (ext.z() > ext[axis]) axis = 2;
    std::vector<BlockIndex> sorted(dirty.begin(), dirty.end());
    std::sort(sorted.begin(), sorted.end(),
              [axis](const BlockIndex& a, const BlockIndex& b) { return a[axis] < b[axis]; });
    const std::size_t half = sorted.size() / 2;
    recompute(std::span<const BlockIndex>(sorted.data(), half));
    recompute(std::span<const BlockIndex>(sorted.data() + half, sorted.size() - half));
    return;
  }

  const std::size_t nx = static_cast<std::size_t>(size.x()),
                    ny = static_cast<std::size_t>(size.y()),
                    nz = static_cast<std::size_t>(size.z());
  auto at = [&](std::size_t x, std::size_t y, std::size_t z) { return x + nx * (y + ny * z); };
  // 0 = obstacle. Cautious: everything is, until a known-empty voxel says otherwise;
  // optimistic: nothing is, until an occupied voxel says so.
  const bool cautious = config_.unknown_is_obstacle;
  std::vector<double> grid(nx * ny * nz, cautious ? 0.0 : kInf);

  const Aabb& bounds = layer_->config().bounds;
  const Index3 vmax = vmin + size;  // exclusive
  const BlockIndex gb0 = TsdfLayer::blockOf(vmin), gb1 = TsdfLayer::blockOf(vmax - Index3::Ones());
  for (int bz = gb0.z(); bz <= gb1.z(); ++bz)
    for (int by = gb0.y(); by <= gb1.y(); ++by)
      for (int bx = gb0.x(); bx <= gb1.x(); ++bx) {
        const TsdfBlock* blk = layer_->block({bx, by, bz});
        const HitBlock* hit_blk = hits_ != nullptr ? hits_->block({bx, by, bz}) : nullptr;
        if (blk == nullptr && (cautious || hit_blk == nullptr)) continue;
        for (int z = 0; z < kBlockSide; ++z)
          for (int y = 0; y < kBlockSide; ++y)
            for (int x = 0; x < kBlockSide; ++x) {
              const Index3 g = TsdfLayer::globalOf({bx, by, bz}, x, y, z);
              if ((g.array() < vmin.array()).any() || (g.array() >= vmax.array()).any()) continue;
              const VoxelState state =
                  blk != nullptr ? layer_->stateOf(blk->at(x, y, z)) : VoxelState::kUnknown;
              const bool hit =
                  hit_blk != nullptr &&
                  hits_->isObstacle(
                      hit_blk->voxels[static_cast<std::size_t>(TsdfBlock::linearIndex(x, y, z))]);
              const bool free =
                  !hit && (cautious ? state == VoxelState::kEmpty : state != VoxelState::kOccupied);
              if (free == !cautious) continue;  // the grid's default already says so
              if (free && config_.outside_bounds_is_obstacle &&
                  !bounds.contains(layer_->voxelCenter(g))) {
                continue;
              }
              const Index3 l = g - vmin;
              grid[at(static_cast<std::size_t>(l.x()), static_cast<std::size_t>(l.y()),
                      static_cast<std::size_t>(l.z()))] = free ? kInf : 0.0;
            }
      }

  // Separable squared EDT, one axis at a time; the lines of a pass are independent, so they
  // are split over threads in slabs of `b` (the passes themselves run in order).
  const std::size_t nmax = std::max({nx, ny, nz});
  auto pass = [&](std::size_t n, std::size_t count_a, std::size_t count_b, auto index) {
    // A thread only for ~64k cells or more: below that, waking it costs more than it saves.
    const int threads =
        threadsFor(n * count_a * count_b, std::size_t{1} << 16, config_.num_threads);
    parallelFor(count_b, threads, [&](int, std::size_t b0, std::size_t b1) {
      std::vector<double> f(nmax), d(nmax), z(nmax + 1);
      std::vector<int> vv(nmax);
      for (std::size_t b = b0; b < b1; ++b)
        for (std::size_t a = 0; a < count_a; ++a) {
          bool any_free = false;
          for (std::size_t i = 0; i < n; ++i) {
            f[i] = grid[index(i, a, b)];
            any_free |= f[i] > 0.0;
          }
          if (!any_free) continue;
          edt1d(f.data(), static_cast<int>(n), d.data(), vv.data(), z.data());
          for (std::size_t i = 0; i < n; ++i) grid[index(i, a, b)] = d[i];
        }
    });
  };
  pass(nx, ny, nz, [&](std::size_t i, std::size_t a, std::size_t b) { return at(i, a, b); });
  pass(ny, nx, nz, [&](std::size_t i, std::size_t a, std::size_t b) { return at(a, i, b); });
  pass(nz, nx, ny, [&](std::size_t i, std::size_t a, std::size_t b) { return at(a, b, i); });

  const float cap = static_cast<float>(config_.max_distance);
  for (const BlockIndex& b : dirty) {
    // Cautious, a block never observed is all obstacle; optimistic, it may still lie near an
    // occupied voxel of a neighbour, so it keeps distances unless they are all at the cap.
    if (cautious && layer_->block(b) == nullptr) {
      blocks_.erase(b);
      continue;
    }
    auto& slot = blocks_[b];
    if (!slot) slot = std::make_unique<DistanceBlock>();
    float nearest = cap;
    for (int zz = 0; zz < kBlockSide; ++zz)
      for (int yy = 0; yy < kBlockSide; ++yy)
        for (int xx = 0; xx < kBlockSide; ++xx) {
          const Index3 l = TsdfLayer::globalOf(b, xx, yy, zz) - vmin;
          const double d2 =
              grid[at(static_cast<std::size_t>(l.x()), static_cast<std::size_t>(l.y()),
                      static_cast<std::size_t>(l.z()))];
          const float d = std::min(cap, static_cast<float>(std::sqrt(d2) * v));
          (*slot)[static_cast<std::size_t>(TsdfBlock::linearIndex(xx, yy, zz))] = d;
          nearest = std::min(nearest, d);
        }
    if (!cautious && nearest >= cap) blocks_.erase(b);  // distance() answers the cap for it
  }
}

double CollisionMap::distance(const Eigen::Vector3d& p_W) const {
  const GlobalVoxelIndex g = layer_->voxelIndexOf(p_W);
  const auto it = blocks_.find(TsdfLayer::blockOf(g));
  if (it == blocks_.end()) return config_.unknown_is_obstacle ? 0.0 : config_.max_distance;
  const Index3 l = TsdfLayer::localOf(g);
  return (*it->second)[static_cast<std::size_t>(TsdfBlock::linearIndex(l.x(), l.y(), l.z()))];
}

bool CollisionMap::isSphereFree(const Eigen::Vector3d& p_W, double radius) const {
  if (!p_W.allFinite()) return false;
  const Eigen::Vector3d c = layer_->voxelCenter(layer_->voxelIndexOf(p_W));
  return distance(p_W) - (p_W - c).norm() >= radius;
}

bool CollisionMap::isSegmentFree(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W,
                                 double radius) const {
  if (!a_W.allFinite() || !b_W.allFinite()) return false;
  const Eigen::Vector3d d = b_W - a_W;
  const double length = d.norm();
  const double min_step = 0.25 * layer_->voxelSize();
  double t = 0.0;
  while (true) {
    const Eigen::Vector3d p = length > 0.0 ? Eigen::Vector3d(a_W + d * (t / length)) : a_W;
    const Eigen::Vector3d c = layer_->voxelCenter(layer_->voxelIndexOf(p));
    const double slack = distance(p) - (p - c).norm() - radius;
    if (slack < 0.0) return false;
    if (t >= length) return true;
    // The clearance lower bound is 1-Lipschitz, so the sphere stays free for `slack` metres.
    t = std::min(length, t + std::max(slack, min_step));
  }
}

}  // namespace gs::mapping
