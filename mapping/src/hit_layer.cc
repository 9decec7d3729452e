#include "gs/mapping/hit_layer.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gs::mapping {
namespace {

inline int fastFloor(double x) {
  const int i = static_cast<int>(x);
  return x < i ? i - 1 : i;
}

// Keeps the hits : misses ratio when a counter would overflow.
void saturate(HitVoxel* v) {
  if (v->hits == std::numeric_limits<std::uint16_t>::max() ||
      v->misses == std::numeric_limits<std::uint16_t>::max()) {
    v->hits = static_cast<std::uint16_t>((v->hits + 1) / 2);
    v->misses = static_cast<std::uint16_t>(v->misses / 2);
  }
}

double depthAt(const DepthFrame& f, std::size_t i) {
  return f.depth_mm.empty() ? static_cast<double>(f.depth_m[i]) : f.depth_mm[i] * 1e-3;
}

}  // namespace

HitLayer::HitLayer(const TsdfLayer* layer, const Config& config) : layer_(layer), config_(config) {}

HitBlock& HitLayer::allocate(const BlockIndex& b) {
  auto& slot = blocks_[b];
  if (!slot) slot = std::make_unique<HitBlock>();
  return *slot;
}

const HitBlock* HitLayer::block(const BlockIndex& b) const {
  const auto it = blocks_.find(b);
  return it == blocks_.end() ? nullptr : it->second.get();
}

bool HitLayer::isObstacle(const GlobalVoxelIndex& v) const {
  const HitBlock* blk = block(TsdfLayer::blockOf(v));
  if (blk == nullptr) return false;
  const Index3 l = TsdfLayer::localOf(v);
  return isObstacle(
      blk->voxels[static_cast<std::size_t>(TsdfBlock::linearIndex(l.x(), l.y(), l.z()))]);
}

std::size_t HitLayer::numObstacleVoxels() const {
  std::size_t n = 0;
  for (const auto& [index, blk] : blocks_)
    for (const HitVoxel& v : blk->voxels) n += isObstacle(v) ? 1 : 0;
  return n;
}

std::vector<BlockIndex> HitLayer::blockIndices() const {
  std::vector<BlockIndex> out;
  out.reserve(blocks_.size());
  for (const auto& [index, blk] : blocks_) out.push_back(index);
  std::sort(out.begin(), out.end(), Index3Less());
  return out;
}

void HitLayer::clear() {
  blocks_.clear();
  frame_ = 0;
}

std::vector<BlockIndex> HitLayer::integrate(const DepthFrame& f,
                                            std::span<const BlockIndex> seen_blocks) {
  ++frame_;
  if (frame_ == 0) ++frame_;  // 0 means "never hit"
  const double v = layer_->voxelSize();
  const double inv_v = 1.0 / v;
  const CameraIntrinsics& k = f.intrinsics;
  const Eigen::Matrix3d R = f.T_W_C.linear();
  const Eigen::Vector3d o_W = f.T_W_C.translation();
  const double max_len = config_.max_ray_length > 0.0 ? config_.max_ray_length
                                                      : std::numeric_limits<double>::infinity();
  std::vector<BlockIndex> flipped;

  // --- Hit votes: every return in range, one vote per voxel and frame. ---------------------
  // Consecutive pixels mostly end in the same voxel, and voxels of a row in the same block:
  // both are remembered so most pixels cost a projection and a compare.
  // The ray of pixel (u, v) in the world is R·(x_u, y_v, 1): per row a base, per pixel one
  // multiply-add per axis, so the loop costs a few flops and a compare per pixel.
  std::vector<double> x_of_u(static_cast<std::size_t>(f.width));
  for (int u = 0; u < f.width; ++u) {
    x_of_u[static_cast<std::size_t>(u)] = (static_cast<double>(u) - k.cx) / k.fx;
  }
  const Eigen::Vector3d r0 = R.col(0), r1 = R.col(1), r2 = R.col(2);
  const double max_len2 = max_len * max_len;
  const float* depth_m = f.depth_m.empty() ? nullptr : f.depth_m.data();
  const std::uint16_t* depth_mm = f.depth_mm.empty() ? nullptr : f.depth_mm.data();
  Index3 last_voxel(std::numeric_limits<int>::min(), 0, 0);
  BlockIndex cached_index(0, 0, 0);
  HitBlock* cached = nullptr;
  for (int row = 0; row < f.height; ++row) {
    const double y = (static_cast<double>(row) - k.cy) / k.fy;
    const Eigen::Vector3d base = y * r1 + r2;
    const std::size_t row_start = static_cast<std::size_t>(row) * static_cast<std::size_t>(f.width);
    for (int u = 0; u < f.width; ++u) {
      const std::size_t i = row_start + static_cast<std::size_t>(u);
      const double d = depth_mm != nullptr ? depth_mm[i] * 1e-3 : static_cast<double>(depth_m[i]);
      if (!(d >= k.min_range) || !(d > 0.0) || d > k.max_range) continue;
      const double x = x_of_u[static_cast<std::size_t>(u)];
      if (d * d * (x * x + y * y + 1.0) > max_len2) continue;
      const double px = o_W.x() + d * (base.x() + x * r0.x());
      const double py = o_W.y() + d * (base.y() + x * r0.y());
      const double pz = o_W.z() + d * (base.z() + x * r0.z());
      const Index3 g(fastFloor(px * inv_v), fastFloor(py * inv_v), fastFloor(pz * inv_v));
      if (g == last_voxel) continue;
      last_voxel = g;
      const BlockIndex b = TsdfLayer::blockOf(g);
      if (cached == nullptr || b != cached_index) {
        cached = &allocate(b);
        cached_index = b;
      }
      const Index3 l = TsdfLayer::localOf(g);
      HitVoxel& hv =
          cached->voxels[static_cast<std::size_t>(TsdfBlock::linearIndex(l.x(), l.y(), l.z()))];
      if (hv.last_hit_frame == frame_) continue;
      const bool before = isObstacle(hv);
      hv.last_hit_frame = frame_;
      ++hv.hits;
      saturate(&hv);
      if (isObstacle(hv) != before) flipped.push_back(b);
    }
  }

  // --- Miss votes: voxels with evidence that this frame saw through. -----------------------
  const Eigen::Matrix3d R_C_W = R.transpose();
  const double margin = config_.miss_margin_voxels * v;
  // The frame saw through point p_W: its pixel's return lies at least `margin` behind it, or
  // it has no return and p_W is in range.
  auto pointSeenThrough = [&](const Eigen::Vector3d& p_W) {
    const Eigen::Vector3d p_C = R_C_W * (p_W - o_W);
    const double zc = p_C.z();
    if (!(zc >= k.min_range) || p_C.norm() > max_len) return false;
    const double pu = k.fx * p_C.x() / zc + k.cx, pv = k.fy * p_C.y() / zc + k.cy;
    if (!(pu >= 0.0 && pv >= 0.0 && pu < f.width && pv < f.height)) return false;
    const std::size_t i = static_cast<std::size_t>(pv) * static_cast<std::size_t>(f.width) +
                          static_cast<std::size_t>(pu);
    const double d = depthAt(f, i);
    const bool no_return = !(d > 0.0) || d > k.max_range;
    const double m = margin + config_.miss_margin_per_z2 * zc * zc;
    return no_return ? zc + m <= k.max_range : d >= zc + m;
  };
  // Strong evidence only: the frame saw through the voxel's centre and all eight corners. A
  // surface in a corner of the voxel (a wall's top edge, a post beside the centre) is hit by
  // some views and missed by rays through the centre of others; its corners' pixels see it.
  const double h = 0.5 * v;
  auto seenThrough = [&](const Eigen::Vector3d& c_W) {
    if (!pointSeenThrough(c_W)) return false;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p(c_W.x() + ((corner & 1) ? h : -h), c_W.y() + ((corner & 2) ? h : -h),
                              c_W.z() + ((corner & 4) ? h : -h));
      if (!pointSeenThrough(p)) return false;
    }
    return true;
  };
  for (const BlockIndex& b : seen_blocks) {
    const auto it = blocks_.find(b);
    if (it == blocks_.end()) continue;
    HitBlock& blk = *it->second;
    for (int z = 0; z < kBlockSide; ++z)
      for (int yy = 0; yy < kBlockSide; ++yy)
        for (int x = 0; x < kBlockSide; ++x) {
          HitVoxel& hv = blk.voxels[static_cast<std::size_t>(TsdfBlock::linearIndex(x, yy, z))];
          if (hv.hits == 0 || hv.last_hit_frame == frame_) continue;
          const Eigen::Vector3d c_W = layer_->voxelCenter(TsdfLayer::globalOf(b, x, yy, z));
          if (!seenThrough(c_W)) continue;
          const bool before = isObstacle(hv);
          ++hv.misses;
          saturate(&hv);
          if (isObstacle(hv) != before) flipped.push_back(b);
        }
  }
  std::sort(flipped.begin(), flipped.end(), Index3Less());
  flipped.erase(std::unique(flipped.begin(), flipped.end()), flipped.end());
  return flipped;
}

}  // namespace gs::mapping
