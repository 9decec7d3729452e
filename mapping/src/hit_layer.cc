#include "gs/mapping/hit_layer.h"

#include "hash.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <iterator>
#include <limits>
#include <ostream>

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

namespace {
constexpr char kHitsMagic[8] = {'G', 'S', 'H', 'I', 'T', 'S', '\0', '\0'};
constexpr std::uint32_t kHitsVersion = 1;
constexpr std::size_t kHitsHeader = 8 + 4 + 8 + 4 + 8;
constexpr std::size_t kHitBlockBytes = 12 + kVoxelsPerBlock * 8;

template <typename T>
void put(std::vector<char>& buf, const T& v) {
  const auto* c = reinterpret_cast<const char*>(&v);
  buf.insert(buf.end(), c, c + sizeof(T));
}
template <typename T>
T get(const char*& p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
  return v;
}
}  // namespace

std::vector<char> HitLayer::serialize() const {
  std::vector<char> buf;
  const std::vector<BlockIndex> indices = blockIndices();
  buf.reserve(kHitsHeader + indices.size() * kHitBlockBytes + 8);
  buf.insert(buf.end(), kHitsMagic, kHitsMagic + sizeof(kHitsMagic));
  put(buf, kHitsVersion);
  put(buf, layer_->voxelSize());
  put(buf, frame_);
  put(buf, static_cast<std::uint64_t>(indices.size()));
  for (const BlockIndex& b : indices) {
    put(buf, static_cast<std::int32_t>(b.x()));
    put(buf, static_cast<std::int32_t>(b.y()));
    put(buf, static_cast<std::int32_t>(b.z()));
    for (const HitVoxel& v : blocks_.at(b)->voxels) {
      put(buf, v.hits);
      put(buf, v.misses);
      put(buf, v.last_hit_frame);
    }
  }
  Fnv1a h;
  h.addBytes(buf.data(), buf.size());
  put(buf, h.value());
  return buf;
}

Status HitLayer::save(std::ostream& out) const {
  const std::vector<char> buf = serialize();
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  if (!out) return Status::error(ErrorCode::kIo, "hit layer: write failed");
  return Status::success();
}

Status HitLayer::load(std::istream& in) {
  const std::vector<char> data((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
  auto bad = [](const std::string& what) {
    return Status::error(ErrorCode::kFormat, "hit layer file: " + what);
  };
  if (data.size() < kHitsHeader + 8) return bad("truncated header");
  if (std::memcmp(data.data(), kHitsMagic, sizeof(kHitsMagic)) != 0) return bad("bad magic");
  std::uint64_t stored;
  std::memcpy(&stored, data.data() + data.size() - 8, 8);
  Fnv1a h;
  h.addBytes(data.data(), data.size() - 8);
  if (h.value() != stored) return bad("checksum mismatch (corrupt or truncated)");
  const char* p = data.data() + sizeof(kHitsMagic);
  const auto version = get<std::uint32_t>(p);
  if (version != kHitsVersion) return bad("unsupported version " + std::to_string(version));
  const auto voxel_size = get<double>(p);
  if (voxel_size != layer_->voxelSize()) {
    return bad("voxel size " + std::to_string(voxel_size) + " m, the map's is " +
               std::to_string(layer_->voxelSize()) + " m");
  }
  const auto frame = get<std::uint32_t>(p);
  const auto count = get<std::uint64_t>(p);
  const std::size_t body = data.size() - kHitsHeader - 8;
  if (count > body / kHitBlockBytes || count * kHitBlockBytes != body) {
    return bad("block count does not match file size");
  }
  std::unordered_map<BlockIndex, std::unique_ptr<HitBlock>, Index3Hash> blocks;
  blocks.reserve(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    const auto x = get<std::int32_t>(p), y = get<std::int32_t>(p), z = get<std::int32_t>(p);
    auto block = std::make_unique<HitBlock>();
    for (HitVoxel& v : block->voxels) {
      v.hits = get<std::uint16_t>(p);
      v.misses = get<std::uint16_t>(p);
      v.last_hit_frame = get<std::uint32_t>(p);
      if (v.last_hit_frame > frame) return bad("a voxel's last hit is after the last frame");
    }
    if (!blocks.emplace(BlockIndex(x, y, z), std::move(block)).second) {
      return bad("duplicate block");
    }
  }
  blocks_ = std::move(blocks);
  frame_ = frame;
  return Status::success();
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
