#include "gs/mapping/ise.h"

#include "neighborhood.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <unordered_set>
#include <vector>

namespace gs::mapping {
namespace {

bool centerInBounds(const TsdfLayer& layer, const GlobalVoxelIndex& v) {
  return layer.config().bounds.contains(layer.voxelCenter(v));
}

// The paper's three conditions given a state look-up around v.
template <typename StateAt>
bool iseConditions(StateAt&& state_at) {
  const auto& off = neighborOffsets();
  if (state_at(Index3(0, 0, 0)) != VoxelState::kEmpty) return false;
  bool unknown6 = false;
  for (int i = 0; i < 6 && !unknown6; ++i) unknown6 = state_at(off[i]) == VoxelState::kUnknown;
  if (!unknown6) return false;
  for (int i = 0; i < 18; ++i) {
    if (state_at(off[i]) == VoxelState::kOccupied) return true;
  }
  return false;
}

}  // namespace

bool isIse(const TsdfLayer& layer, const GlobalVoxelIndex& v) {
  if (!centerInBounds(layer, v)) return false;
  return iseConditions([&](const Index3& d) { return layer.state(v + d); });
}

bool isScannedElement(const TsdfLayer& layer, const GlobalVoxelIndex& v) {
  const auto& off = neighborOffsets();
  for (int i = 0; i < 6; ++i) {
    if (layer.state(v + off[i]) == VoxelState::kUnknown) return false;
  }
  return true;
}

Eigen::Vector3d iseViewDirection(const TsdfLayer& layer, const GlobalVoxelIndex& v) {
  const double w_th = layer.config().w_th;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (const Index3& d : neighborOffsets()) {
    const double w = layer.state(v + d) == VoxelState::kOccupied ? -w_th : w_th;
    n += w * d.cast<double>().normalized();
  }
  return n;
}

Eigen::Vector3d iseFrontierDirection(const TsdfLayer& layer, const GlobalVoxelIndex& v,
                                     const Eigen::Vector3d& n_v, int radius) {
  const double n_norm = n_v.norm();
  if (radius < 1 || !std::isfinite(n_norm) || n_norm < 1e-9) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d n = n_v / n_norm;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int z = -radius; z <= radius; ++z)
    for (int y = -radius; y <= radius; ++y)
      for (int x = -radius; x <= radius; ++x) {
        const Eigen::Vector3d d(x, y, z);
        if (d.dot(n) < -1.0 - 1e-9) continue;  // the solid's unknown inside
        if (layer.state(v + Index3(x, y, z)) == VoxelState::kUnknown) sum += d;
      }
  const Eigen::Vector3d tangential = sum - sum.dot(n) * n;
  const double t = tangential.norm();
  return t < 1.0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(tangential / t);
}

IseTracker::IseTracker(const TsdfLayer* layer) : layer_(layer) {}

void IseTracker::setFlag(const GlobalVoxelIndex& v, bool is_ise) {
  const BlockIndex b = TsdfLayer::blockOf(v);
  auto it = flags_.find(b);
  if (it == flags_.end()) {
    if (!is_ise) return;
    it = flags_.emplace(b, std::bitset<kVoxelsPerBlock>()).first;
  }
  const Index3 l = TsdfLayer::localOf(v);
  const int li = TsdfBlock::linearIndex(l.x(), l.y(), l.z());
  if (it->second.test(static_cast<std::size_t>(li)) == is_ise) return;
  it->second.set(static_cast<std::size_t>(li), is_ise);
  if (is_ise) {
    ++count_;
  } else {
    --count_;
    if (it->second.none()) flags_.erase(it);
  }
  for (auto& [id, pending] : subscribers_) {
    auto [pit, inserted] = pending.changes.emplace(v, is_ise);
    // An addition then a removal (or the reverse) since the last poll cancels out.
    if (!inserted) pending.changes.erase(pit);
  }
}

void IseTracker::update(std::span<const BlockIndex> changed_blocks) {
  // A voxel's test reads its 18-neighbourhood, so the voxels to re-test are those within one
  // voxel of a changed block: they lie in the changed blocks and their 26 neighbours. Each such
  // block is tested as a whole with bit-parallel row masks (x along the bits), and only the
  // voxels in the one-voxel shell of some changed block take the new answer, exactly the set
  // the per-voxel formulation re-tests.
  if (changed_blocks.empty()) return;
  std::unordered_set<BlockIndex, Index3Hash> changed(changed_blocks.begin(), changed_blocks.end());
  std::vector<BlockIndex> todo;
  todo.reserve(changed.size() * 4);
  {
    std::unordered_set<BlockIndex, Index3Hash> seen;
    seen.reserve(changed.size() * 4);
    for (const BlockIndex& c : changed)
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const BlockIndex b = c + BlockIndex(dx, dy, dz);
            if (seen.insert(b).second) todo.push_back(b);
          }
  }
  std::sort(todo.begin(), todo.end(), Index3Less());

  const Aabb& bounds = layer_->config().bounds;
  const float w_th = layer_->config().w_th;
  constexpr int kR = kBlockSide + 2;  // rows over local -1 .. 8, bit i = local x i-1
  static const TsdfVoxel kZero{};
  for (const BlockIndex& b : todo) {
    // Which voxels of b to re-test: per (y, z) row a mask of x, from the changed neighbours.
    std::uint8_t retest[kBlockSide][kBlockSide] = {};
    bool any = false;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!changed.count(b - BlockIndex(dx, dy, dz))) continue;
          // The changed block's shell covers all of b along an axis with offset 0, else the
          // single layer facing it.
          auto range = [](int d, int* lo, int* hi) {
            *lo = d > 0 ? 0 : d < 0 ? kBlockSide - 1 : 0;
            *hi = d > 0 ? 0 : kBlockSide - 1;
          };
          int x0, x1, y0, y1, z0, z1;
          range(dx, &x0, &x1);
          range(dy, &y0, &y1);
          range(dz, &z0, &z1);
          const auto xmask = static_cast<std::uint8_t>(((1u << (x1 + 1)) - 1) & ~((1u << x0) - 1));
          for (int z = z0; z <= z1; ++z)
            for (int y = y0; y <= y1; ++y) retest[z][y] |= xmask;
          any = true;
        }
    if (!any) continue;

    std::bitset<kVoxelsPerBlock> fresh;
    if (layer_->block(b) != nullptr) {
      const TsdfBlock* around[27];
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            around[(dx + 1) + 3 * (dy + 1) + 9 * (dz + 1)] =
                layer_->block(b + BlockIndex(dx, dy, dz));
          }
      // Empty / unknown / occupied row masks over local -1 .. 8 (same rules as stateOf()).
      std::uint16_t em[kR][kR], un[kR][kR], oc[kR][kR];
      for (int z = -1; z <= kBlockSide; ++z)
        for (int y = -1; y <= kBlockSide; ++y) {
          std::uint16_t e = 0, u = 0, o = 0;
          const int by = (y + kBlockSide) >> kBlockShift, bz = (z + kBlockSide) >> kBlockShift;
          for (int x = -1; x <= kBlockSide; ++x) {
            const TsdfBlock* blk = around[((x + kBlockSide) >> kBlockShift) + 3 * by + 9 * bz];
            const auto bit = static_cast<std::uint16_t>(1u << (x + 1));
            // A missing block reads as zero voxels, as in Neighborhood.
            const TsdfVoxel& vox =
                blk == nullptr
                    ? kZero
                    : blk->at(x & (kBlockSide - 1), y & (kBlockSide - 1), z & (kBlockSide - 1));
            if (vox.weight < w_th) {
              u |= bit;
            } else if (vox.distance <= 0.0f) {
              o |= bit;
            } else {
              e |= bit;
            }
          }
          em[z + 1][y + 1] = e;
          un[z + 1][y + 1] = u;
          oc[z + 1][y + 1] = o;
        }
      auto spread = [](std::uint16_t m) {
        return static_cast<std::uint16_t>(m | (m << 1) | (m >> 1));
      };
      for (int z = 0; z < kBlockSide; ++z)
        for (int y = 0; y < kBlockSide; ++y) {
          if (retest[z][y] == 0) continue;
          const int zi = z + 1, yi = y + 1;
          const std::uint16_t e = em[zi][yi];
          if (e == 0) continue;
          const std::uint16_t uc = un[zi][yi];
          const std::uint16_t u6 =
              static_cast<std::uint16_t>((uc << 1) | (uc >> 1) | un[zi][yi - 1] | un[zi][yi + 1] |
                                         un[zi - 1][yi] | un[zi + 1][yi]);
          const std::uint16_t oc0 = oc[zi][yi];
          // N18: x±1 in the row, the 4 face rows with x-1..x+1, the 4 edge rows at x.
          const std::uint16_t o18 = static_cast<std::uint16_t>(
              (oc0 << 1) | (oc0 >> 1) | spread(oc[zi][yi - 1]) | spread(oc[zi][yi + 1]) |
              spread(oc[zi - 1][yi]) | spread(oc[zi + 1][yi]) | oc[zi - 1][yi - 1] |
              oc[zi - 1][yi + 1] | oc[zi + 1][yi - 1] | oc[zi + 1][yi + 1]);
          const unsigned ise = (static_cast<unsigned>(e & u6 & o18) >> 1) & 0xFFu;
          for (unsigned m = ise; m != 0; m &= m - 1) {
            const int x = std::countr_zero(m);
            if (!bounds.contains(layer_->voxelCenter(TsdfLayer::globalOf(b, x, y, z)))) continue;
            fresh.set(static_cast<std::size_t>(TsdfBlock::linearIndex(x, y, z)));
          }
        }
    }
    const auto it = flags_.find(b);
    if (it == flags_.end() && fresh.none()) continue;
    // Voxels outside the re-test mask keep their flag.
    std::bitset<kVoxelsPerBlock> mask;
    for (int z = 0; z < kBlockSide; ++z)
      for (int y = 0; y < kBlockSide; ++y)
        for (unsigned m = retest[z][y]; m != 0; m &= m - 1) {
          mask.set(static_cast<std::size_t>(TsdfBlock::linearIndex(std::countr_zero(m), y, z)));
        }
    const std::bitset<kVoxelsPerBlock> old =
        it == flags_.end() ? std::bitset<kVoxelsPerBlock>() : it->second;
    const std::bitset<kVoxelsPerBlock> diff = (old ^ fresh) & mask;
    if (diff.none()) continue;
    for (int i = 0; i < kVoxelsPerBlock; ++i) {
      if (!diff.test(static_cast<std::size_t>(i))) continue;
      setFlag(TsdfLayer::globalOf(b, i % kBlockSide, (i / kBlockSide) % kBlockSide,
                                  i / (kBlockSide * kBlockSide)),
              fresh.test(static_cast<std::size_t>(i)));
    }
  }
}

void IseTracker::recomputeAll() {
  // Clear every flag that is no longer backed by a block, then re-test every block.
  std::vector<GlobalVoxelIndex> stale;
  for (const auto& [b, bits] : flags_) {
    if (layer_->block(b) != nullptr) continue;
    for (int i = 0; i < kVoxelsPerBlock; ++i) {
      if (bits.test(static_cast<std::size_t>(i))) {
        stale.push_back(TsdfLayer::globalOf(b, i % kBlockSide, (i / kBlockSide) % kBlockSide,
                                            i / (kBlockSide * kBlockSide)));
      }
    }
  }
  for (const auto& v : stale) setFlag(v, false);
  const std::vector<BlockIndex> all = layer_->blockIndices();
  update(all);
}

bool IseTracker::contains(const GlobalVoxelIndex& v) const {
  const auto it = flags_.find(TsdfLayer::blockOf(v));
  if (it == flags_.end()) return false;
  const Index3 l = TsdfLayer::localOf(v);
  return it->second.test(static_cast<std::size_t>(TsdfBlock::linearIndex(l.x(), l.y(), l.z())));
}

std::vector<GlobalVoxelIndex> IseTracker::ises() const {
  std::vector<GlobalVoxelIndex> out;
  out.reserve(count_);
  for (const auto& [b, bits] : flags_) {
    for (int i = 0; i < kVoxelsPerBlock; ++i) {
      if (bits.test(static_cast<std::size_t>(i))) {
        out.push_back(TsdfLayer::globalOf(b, i % kBlockSide, (i / kBlockSide) % kBlockSide,
                                          i / (kBlockSide * kBlockSide)));
      }
    }
  }
  std::sort(out.begin(), out.end(), Index3Less());
  return out;
}

IseTracker::SubscriberId IseTracker::subscribe() {
  const SubscriberId id = next_id_++;
  Pending& p = subscribers_[id];
  for (const auto& v : ises()) p.changes.emplace(v, true);
  return id;
}

void IseTracker::unsubscribe(SubscriberId id) { subscribers_.erase(id); }

IseDelta IseTracker::poll(SubscriberId id) {
  IseDelta delta;
  const auto it = subscribers_.find(id);
  if (it == subscribers_.end()) return delta;
  for (const auto& [v, added] : it->second.changes) {
    (added ? delta.added : delta.removed).push_back(v);
  }
  it->second.changes.clear();
  std::sort(delta.added.begin(), delta.added.end(), Index3Less());
  std::sort(delta.removed.begin(), delta.removed.end(), Index3Less());
  return delta;
}

}  // namespace gs::mapping
