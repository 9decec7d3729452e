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

// Unit direction along the surface from v towards where the surface is still unknown: the sum
// of the offsets (in voxels) to the unknown voxels within `radius` voxels of v that lie in
// front of the surface or in its own layer (offset·n̂_v >= -1: the unseen continuation of the
// surface counts, the unknown inside of a solid deeper than that does not), projected onto
// the plane normal to n_v. Zero when n_v is zero or non-finite, radius < 1, or the unknown
// voxels are balanced around v (projected sum shorter than one voxel). Not in the paper: the
// planner may aim a viewpoint past its ISE along it, so the frame sees new surface rather than
// the half already mapped.
Eigen::Vector3d iseFrontierDirection(const TsdfLayer& layer, const GlobalVoxelIndex& v,
                                     const Eigen::Vector3d& n_v, int radius = 2);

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
