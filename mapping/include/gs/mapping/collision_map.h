// CollisionMap: clearance queries for the planner. Keeps, for every known-empty voxel, the
// Euclidean distance from its centre to the nearest occupied-or-unknown voxel centre, capped
// at Config::max_distance (an ESDF of the non-free space). By default unknown space — including
// blocks never observed — counts as obstacle ("cautious navigation"); with
// unknown_is_obstacle = false only occupied voxels do ("optimistic navigation", an option for
// experiments: a UAV may then fly into surface it has not seen). Updated incrementally from the
// changed blocks: only blocks within max_distance of a change are recomputed.
//
// Occupied means the TSDF says so or, when a HitLayer is given, the hit evidence does: the
// TSDF's sign averages away surfaces thinner than a voxel seen from both sides (see
// hit_layer.h), hits keep them.
#pragma once

#include "gs/mapping/hit_layer.h"
#include "gs/mapping/tsdf_layer.h"
#include "gs/mapping/types.h"

#include <array>
#include <memory>
#include <span>
#include <unordered_map>

namespace gs::mapping {

struct CollisionMapConfig {
  double max_distance = 2.0;                // [m] distances saturate here; must exceed query radii
  bool outside_bounds_is_obstacle = false;  // treat space outside mission bounds as blocked
  bool unknown_is_obstacle = true;          // false: only occupied voxels are obstacles
  // Threads for the distance transform's lines (each line is independent: the same distances
  // for any count).
  int num_threads = 1;
};

class CollisionMap {
 public:
  using Config = CollisionMapConfig;

  // Neither pointer is owned; `hits` may be null (obstacles from the TSDF alone). Call
  // update() with the blocks either layer changed.
  CollisionMap(const TsdfLayer* layer, const Config& config = Config(),
               const HitLayer* hits = nullptr);

  const Config& config() const { return config_; }
  void update(std::span<const BlockIndex> changed_blocks);
  void recomputeAll();

  // Distance [m] from the centre of the voxel containing p_W to the nearest obstacle voxel
  // centre, in [0, max_distance]; 0 when that voxel is itself an obstacle.
  double distance(const Eigen::Vector3d& p_W) const;

  // True when no occupied-or-unknown voxel centre lies within `radius` of p_W (conservative:
  // uses distance(p) minus the offset of p from its voxel centre). radius must not exceed
  // max_distance minus one voxel diagonal, or the answer is false.
  bool isSphereFree(const Eigen::Vector3d& p_W, double radius) const;

  // Sphere sweep from a to b: every point of the segment passes isSphereFree. Steps by the
  // available clearance, so long free segments cost few look-ups.
  bool isSegmentFree(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W, double radius) const;

  std::size_t numBlocks() const { return blocks_.size(); }

 private:
  using DistanceBlock = std::array<float, kVoxelsPerBlock>;
  void recompute(std::span<const BlockIndex> dirty_blocks);

  const TsdfLayer* layer_;
  const HitLayer* hits_;
  Config config_;
  std::unordered_map<BlockIndex, std::unique_ptr<DistanceBlock>, Index3Hash> blocks_;
};

}  // namespace gs::mapping
