// Clustering of viewpoints by path distance on the roadmap (paper IV-B): a pose joins a cluster
// when its path distance to some member is below d_v (single linkage, so clusters are the
// connected components of the "closer than d_v" graph). A pose left alone retries with d_v
// grown in steps up to d_v_max and joins the cluster of the first neighbour it finds.
#pragma once

#include "gs/planner/common.h"
#include "gs/planner/roadmap/roadmap.h"

#include <cstdint>
#include <span>
#include <vector>

namespace gs::planner {

struct ClusteringConfig {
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

ClusteringResult clusterPoses(const PoseNeighbourhood& neighbourhood,
                              const ClusteringConfig& config);

}  // namespace gs::planner
