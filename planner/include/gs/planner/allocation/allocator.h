#pragma once
// Allocation of clusters to UAVs behind one interface (OMPL style: strategy objects chosen at
// run time, e.g. from the scenario's `planner: tsga|nnb`).

#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "gs/planner/allocation/cluster_graph.h"

namespace gs::planner::allocation {

struct UavAssignment {
  int uav = 0;                // index into the graph's UAV start nodes
  std::vector<int> clusters;  // in visiting order
  double utility = 0.0;       // sum of f over consecutive pairs from the UAV's start node
};

struct Allocation {
  std::vector<UavAssignment> assignments;  // one per requested UAV, in request order

  double totalUtility() const;
  // Owner UAV per cluster, -1 when unassigned.
  std::vector<int> owners(int num_clusters) const;
};

class Allocator {
 public:
  virtual ~Allocator() = default;
  virtual std::string_view name() const = 0;
  // Plans the UAVs `uavs` (distinct UAV indices) over every cluster not in `excluded` (e.g. the
  // clusters other UAVs still hold when an idle UAV asks for work). Throws
  // std::invalid_argument on an invalid graph or index.
  virtual Allocation allocate(const ClusterGraph& graph, std::span<const int> uavs,
                              std::span<const int> excluded = {}) const = 0;
};

using AllocatorPtr = std::shared_ptr<const Allocator>;

// Shared argument checks; returns the per-cluster availability mask.
std::vector<char> checkAllocationRequest(const ClusterGraph& graph, std::span<const int> uavs,
                                         std::span<const int> excluded);

// Tours for the UAVs `asking` (in that order), e.g. those that finished or drained their plans.
// With `whole_fleet` the allocation runs over every UAV of the graph (paper Algorithm 1 assigns
// over all N), so the UAVs keeping their plans take the clusters nearer them than to an asking
// UAV, and only the asking UAVs' tours are returned; should an asking UAV get no cluster that
// way, the allocation among the asking UAVs alone is returned instead, so no asking UAV idles
// while clusters are free. Without `whole_fleet`: allocator.allocate(graph, asking).
Allocation allocateFor(const Allocator& allocator, const ClusterGraph& graph,
                       std::span<const int> asking, bool whole_fleet);

// Moves, in each assignment, the cluster of highest utility f from the UAV's start node to the
// front (ties: the earlier one in the tour); the others keep their tour order. For a UAV sent
// only the head of its tour: eq. (3) penalises a hop only through the gain of the cluster it
// enters, so a maxATSP tour puts low-gain clusters in front of a valuable one as stepping
// stones (the hop into them costs little utility and shortens the hop after); a plan flown
// one cluster at a time never reaches the tour's later clusters as planned, and would fly
// the stepping stone alone. Utilities are read from `graph`; clusters outside it throw.
void leadWithBestUtility(const ClusterGraph& graph, Allocation& allocation);

// Sum of f along start -> clusters[0] -> clusters[1] ...
double sequenceUtility(const ClusterGraph& graph, int uav, std::span<const int> clusters);

}  // namespace gs::planner::allocation
