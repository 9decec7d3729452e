// Clustering of viewpoints by path distance on the roadmap (paper IV-B): a pose belongs to a
// cluster when its path distance to a member is below d_v; a pose left alone retries with d_v
// grown in steps up to d_v_max and joins the cluster of the first neighbour it finds.
//
// Two readings of "a member within d_v" are offered:
//  - kSeeded (default): poses are taken in order of decreasing priority (e.g. |C_q|); each pose
//    not yet clustered seeds a cluster and claims every unclustered pose within d_v of it.
//    Every member is within d_v of its seed, so clusters stay compact (diameter < 2·d_v) even
//    on a dense frontier band, which keeps the allocators' cluster graph fine-grained.
//  - kSingleLinkage: the transitive closure (connected components of the "closer than d_v"
//    graph); on a continuous frontier this chains into few, very long clusters.
#pragma once

#include "gs/planner/common.h"
#include "gs/planner/roadmap/roadmap.h"

#include <cstdint>
#include <span>
#include <vector>

namespace gs::planner {

struct ClusteringConfig {
  enum class Mode { kSeeded, kSingleLinkage };
  Mode mode = Mode::kSeeded;
  double d_v = 2.0;       // [m] Table I
  double d_v_max = 5.0;   // [m]
  double d_v_step = 0.5;  // [m] growth step for isolated poses
};

// Path distances from each pose to the poses within d_v_max (sparse, sorted by distance).
struct PoseNeighbour {
  std::uint32_t pose;
  double distance;
};
using PoseNeighbourhood = std::vector<std::vector<PoseNeighbour>>;

Status validate(const ClusteringConfig& config);

// One bounded multi-query search per pose (parallel over poses). pose_queries[i] is pose i's
// roadmap query id.
PoseNeighbourhood poseNeighbourhood(const Roadmap& roadmap, std::span<const QueryId> pose_queries,
                                    double max_distance, const ParallelFor& parallel_for = {});

struct ClusteringResult {
  Status status;
  std::vector<std::vector<std::uint32_t>> clusters;  // member pose indices, sorted; clusters
                                                     // ordered by their smallest member
  std::vector<int> cluster_of;                       // per pose
  std::size_t grown = 0;  // isolated poses that joined a cluster with a grown d_v
};

// priority (optional, one per pose): seeds are taken highest first, ties by index.
ClusteringResult clusterPoses(const PoseNeighbourhood& neighbourhood,
                              const ClusteringConfig& config,
                              std::span<const double> priority = {});

}  // namespace gs::planner
