// What a planning round keeps from the rounds before it (issue 21, incremental rounds): per ISE
// its viewpoint (or that it has none), per viewpoint pose the line-of-sight answers of the gain.
// Both depend only on the map within a known reach of the ISE or the pose (viewpoints.h:
// viewpointReach; gain: the camera range), so an entry stays valid until the map changes within
// that reach, and a cached answer is bit-identical to a recomputed one: rounds with the cache
// give the same RoundResult as rounds without it (tests/planner/test_round_cache.cpp).
// Internal to gs_planner: RoundPlanner owns one and calls it from a single thread, between the
// parallel stages.
#pragma once

#include "gs/mapping/types.h"
#include "gs/planner/common.h"
#include "gs/planner/gain/gain.h"
#include "gs/planner/viewpoints/viewpoints.h"

#include <cstdint>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

namespace gs::planner {

class RoundCache {
 public:
  struct Reach {
    double viewpoint = 0.0;  // [m] from an ISE: its viewpoint depends on the map within this
    double gain = 0.0;       // [m] from a pose: which ISEs it sees depends on the map within this
  };
  explicit RoundCache(const Reach& reach) : reach_(reach) {}

  // The map changed inside these blocks (side block_size [m]): forget every entry within reach.
  void mapChanged(std::span<const mapping::BlockIndex> blocks, double block_size);
  void clear();

  // generateViewpoints with the cache: ISEs whose input is unchanged since a round in which
  // their viewpoint was computed, and whose surroundings did not change, are taken from it;
  // the others are computed (with parallel_for) and remembered. Same result as
  // generateViewpoints(map, ises, config, parallel_for).
  ViewpointResult viewpoints(const PlannerMap& map, std::span<const IseInput> ises,
                             const ViewpointConfig& config, const ParallelFor& parallel_for);

  // visibleIses with the cache: for a pose seen in an earlier round with no map change within
  // its reach, the line of sight to each ISE evaluated then is taken from it; ISEs it did not
  // evaluate (new ones, or held by another UAV then) are evaluated now. Same result as
  // visibleIses(map, ises, poses, config, parallel_for).
  std::vector<std::vector<std::uint32_t>> visible(const PlannerMap& map,
                                                  std::span<const IseInput> ises,
                                                  std::span<const Pose4> poses,
                                                  const GainConfig& config,
                                                  const ParallelFor& parallel_for);

  struct Stats {
    std::size_t viewpoint_hits = 0, viewpoint_misses = 0;  // ISEs, last round
    std::size_t gain_hits = 0, gain_misses = 0;            // line-of-sight answers, last round
  };
  const Stats& stats() const { return stats_; }

 private:
  struct ViewpointEntry {
    IseInput input;                  // what it was computed from (compared bit for bit)
    std::optional<Viewpoint> found;  // source_ises left empty; none: C_rem
    std::uint64_t last_used = 0;     // round counter, for eviction
  };
  // Compared and hashed bit for bit (so -0.0 and 0.0 are two keys, consistently).
  struct PoseKey {
    double x, y, z, yaw;
    bool operator==(const PoseKey& o) const;
  };
  struct PoseKeyHash {
    std::size_t operator()(const PoseKey& k) const;
  };
  struct PoseEntry {
    Eigen::Vector3d position_W = Eigen::Vector3d::Zero();
    // Line of sight per ISE voxel evaluated from this pose (in the FOV and range), sorted by
    // voxel (Index3Less).
    std::vector<std::pair<mapping::GlobalVoxelIndex, bool>> line_of_sight;
    std::uint64_t last_used = 0;
  };

  Reach reach_;
  std::unordered_map<mapping::GlobalVoxelIndex, ViewpointEntry, mapping::Index3Hash> viewpoints_;
  std::unordered_map<PoseKey, PoseEntry, PoseKeyHash> poses_;
  std::uint64_t round_ = 0;
  Stats stats_;
};

}  // namespace gs::planner
