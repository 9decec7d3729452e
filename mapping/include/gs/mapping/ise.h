// ISE detection (paper IV-B a–c) and the incremental ISE set.
// A voxel v is an Incomplete Surface Element when
//   a) v is empty (known, phi > 0),
//   b) one of its 6-neighbours is unknown,
//   c) one of its 18-neighbours is occupied,
// and v's centre lies inside the mission bounds. A scanned element has all 6-neighbours known.
#pragma once

#include "gs/mapping/tsdf_layer.h"
#include "gs/mapping/types.h"

#include <bitset>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

namespace gs::mapping {

bool isIse(const TsdfLayer& layer, const GlobalVoxelIndex& v);
bool isScannedElement(const TsdfLayer& layer, const GlobalVoxelIndex& v);

// n_v = Σ_{c ∈ N26(v)} w'(c)·(c − v)/|c − v|, w' = −W_th if c is occupied else +W_th.
// Not normalised (paper IV-B); points away from the occupied side.
Eigen::Vector3d iseViewDirection(const TsdfLayer& layer, const GlobalVoxelIndex& v);

struct IseDelta {
  std::vector<GlobalVoxelIndex> added;    // sorted by Index3Less
  std::vector<GlobalVoxelIndex> removed;  // sorted by Index3Less
};

// Keeps the ISE set of a layer up to date from the blocks an integration changed: only the
// voxels of those blocks and the one-voxel shell around them are re-tested.
class IseTracker {
 public:
  using SubscriberId = int;

  explicit IseTracker(const TsdfLayer* layer);  // not owned; starts empty (call recomputeAll)

  void update(std::span<const BlockIndex> changed_blocks);
  void recomputeAll();  // from scratch over every allocated block (tests, after load)

  bool contains(const GlobalVoxelIndex& v) const;
  std::size_t size() const { return count_; }
  std::vector<GlobalVoxelIndex> ises() const;  // sorted by Index3Less

  // Each subscriber sees the net additions/removals since its previous poll(); its first poll
  // returns the whole current set as additions.
  SubscriberId subscribe();
  void unsubscribe(SubscriberId id);
  IseDelta poll(SubscriberId id);

 private:
  struct Pending {
    std::unordered_map<GlobalVoxelIndex, bool, Index3Hash> changes;  // true = added
  };
  void setFlag(const GlobalVoxelIndex& v, bool is_ise);

  const TsdfLayer* layer_;
  std::unordered_map<BlockIndex, std::bitset<kVoxelsPerBlock>, Index3Hash> flags_;
  std::size_t count_ = 0;
  std::unordered_map<SubscriberId, Pending> subscribers_;
  SubscriberId next_id_ = 1;
};

}  // namespace gs::mapping
