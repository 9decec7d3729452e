// One planning round (paper IV-B and the start of IV-C), as the ground station runs it:
//   ISEs → viewpoints → aggregation → gain (C_q) → roadmap update (invalidate, grow, densify,
//   insert viewpoints and UAVs) → distances (UAV→pose, pose↔pose within d_v_max) → clusters
//   (gain g(u), C_u) → cluster links (closest pose pair between clusters, intra-cluster matrix).
// The roadmap persists in the RoundPlanner between rounds; the map view it reads must be updated
// in place by the caller, who reports the changed blocks with mapChanged(). Everything decided is
// returned as plain data (RoundResult) for the allocators, the server and the dashboard.
#pragma once

#include "gs/mapping/ise.h"
#include "gs/mapping/tsdf_layer.h"
#include "gs/planner/clustering/clustering.h"
#include "gs/planner/common.h"
#include "gs/planner/gain/gain.h"
#include "gs/planner/map_view.h"
#include "gs/planner/roadmap/roadmap.h"
#include "gs/planner/viewpoints/viewpoints.h"

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace gs::planner {

class RoundCache;

struct UavState {
  std::uint32_t id = 0;
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  double collision_radius = 1.0;  // [m] used as obstacle radius for the other UAVs' paths
};

struct RoundConfig {
  ViewpointConfig viewpoints;   // δ_pose, camera, alternatives, ε / θ
  ClusteringConfig clustering;  // d_v, d_v_max
  Roadmap::Config roadmap;      // bounds must be set (mission bounds)
  double gain_fov_margin_deg = 0.0;
  std::size_t max_new_milestones_per_round = 20000;
  bool densify_near_viewpoints = true;
  bool compute_cluster_links = true;  // cluster-to-cluster distances (allocator input)
  // Keep each ISE's viewpoint and each pose's line-of-sight answers between rounds until the
  // map changes within their reach (round_cache.h): the same result, computed for what changed.
  bool reuse_between_rounds = true;
};

struct Cluster {
  std::vector<std::uint32_t> viewpoints;  // indices into RoundResult::viewpoints, sorted
  std::vector<std::uint32_t> covered;     // C_u: ISE indices, sorted
  double gain = 0.0;                      // g(u) = |C_u| / |C|
  // Row-major m×m path distances between the members (m = viewpoints.size()), [i][j] from
  // viewpoints[i] to viewpoints[j]; kUnreachable when no roadmap path exists.
  std::vector<double> member_distance;
};

// Shortest roadmap path from any pose of cluster `from` to any pose of cluster `to`: the exit
// pose of `from` and the entry pose of `to` (viewpoint indices), DESIGN "closest pair".
struct ClusterLink {
  double distance = kUnreachable;
  std::uint32_t exit_viewpoint = 0;
  std::uint32_t entry_viewpoint = 0;
};

struct RoundTiming {  // [ms]
  double viewpoints = 0, aggregation = 0, gain = 0, roadmap = 0, distances = 0, clustering = 0,
         cluster_links = 0, total = 0;
};

// What the last round took from earlier rounds instead of computing (reuse_between_rounds).
struct RoundReuse {
  std::size_t viewpoints_kept = 0, viewpoints_computed = 0;    // per ISE
  std::size_t sight_lines_kept = 0, sight_lines_computed = 0;  // per (pose, ISE) pair
};

struct RoundResult {
  Status status;                                    // on error the rest is empty
  std::size_t num_ises = 0;                         // |C|
  std::vector<std::uint32_t> unreachable_ises;      // C_rem: no valid viewpoint (ISE indices)
  std::vector<Viewpoint> viewpoints;                // aggregated
  std::vector<std::vector<std::uint32_t>> visible;  // C_q per viewpoint, sorted ISE indices
  std::vector<QueryId> viewpoint_query;             // roadmap query id per viewpoint
  std::vector<QueryId> uav_query;                   // roadmap query id per UAV (input order)
  std::vector<std::uint32_t> unreached_viewpoints;  // valid pose but no roadmap path from any UAV
  std::vector<std::uint32_t> unreached_ises;        // reachable pose exists for none of these
  std::vector<Cluster> clusters;                    // over reached viewpoints only
  std::vector<int> viewpoint_cluster;               // per viewpoint, -1 if unreached
  std::vector<std::vector<double>> uav_distance;    // [uav][viewpoint] path length [m]
  std::vector<ClusterLink> cluster_links;           // row-major clusters × clusters (from, to)
  std::vector<std::vector<ClusterLink>> uav_cluster_links;  // [uav][cluster]: entry pose, length
  std::size_t grown_isolated = 0;                           // poses clustered with a grown d_v
  RoadmapStats roadmap;
  RoundTiming ms;
  RoundReuse reuse;

  const ClusterLink& link(std::size_t from, std::size_t to) const {
    return cluster_links[from * clusters.size() + to];
  }
};

class RoundPlanner {
 public:
  // map is not owned and must outlive the planner.
  RoundPlanner(const PlannerMap* map, const RoundConfig& config);
  ~RoundPlanner();

  const Status& status() const;  // config errors
  const RoundConfig& config() const { return config_; }

  // The map changed inside these blocks since the last round (forwarded to the roadmap).
  void mapChanged(std::span<const mapping::BlockIndex> blocks, double block_size);

  // Runs one round. Errors (status not ok, nothing else filled): no UAV, a UAV with a non-finite
  // or out-of-bounds position, duplicate UAV ids. An empty ISE set is not an error: the result
  // has no viewpoints and no clusters. The result's query ids stay valid in roadmap() until the
  // next run(), so paths can be asked for with roadmap().findPath().
  RoundResult run(std::span<const IseInput> ises, std::span<const UavState> uavs,
                  const ParallelFor& parallel_for = {});

  const Roadmap& roadmap() const;
  // One more roadmap query for the last run (e.g. an exploration target), valid like the
  // run's own until the next run(). Fails as Roadmap::addQuery does.
  Status addQuery(const Eigen::Vector3d& p_W, QueryId* id);

  // Collision-free, shortcut path for UAV `uav_index` (into the last run's UAVs) to viewpoint
  // `viewpoint`, avoiding the other UAVs' current positions (their collision radius plus ours).
  Status pathToViewpoint(const RoundResult& round, std::span<const UavState> uavs,
                         std::size_t uav_index, std::uint32_t viewpoint, RoadmapPath* path) const;

 private:
  const PlannerMap* map_;
  RoundConfig config_;
  std::unique_ptr<Roadmap> roadmap_;
  std::unique_ptr<RoundCache> cache_;  // null unless reuse_between_rounds
  Status status_;
};

// ISE inputs from the mapping library: voxel centres and n_v for the given ISE voxels, and
// their frontier directions over `frontier_radius` voxels (0: not computed, left zero).
std::vector<IseInput> makeIseInputs(const mapping::TsdfLayer& layer,
                                    std::span<const mapping::GlobalVoxelIndex> ise_voxels,
                                    int frontier_radius = 0);

}  // namespace gs::planner
