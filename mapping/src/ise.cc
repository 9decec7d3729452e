#include "gs/mapping/ise.h"

#include "neighborhood.h"

#include <algorithm>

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
  const Aabb& bounds = layer_->config().bounds;
  for (const BlockIndex& b : changed_blocks) {
    const Neighborhood nb(*layer_, b);
    for (int z = -1; z <= kBlockSide; ++z)
      for (int y = -1; y <= kBlockSide; ++y)
        for (int x = -1; x <= kBlockSide; ++x) {
          const GlobalVoxelIndex g = TsdfLayer::globalOf(b, x, y, z);
          bool ise = iseConditions(
              [&](const Index3& d) { return nb.state(x + d.x(), y + d.y(), z + d.z()); });
          if (ise) ise = bounds.contains(layer_->voxelCenter(g));
          setFlag(g, ise);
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
