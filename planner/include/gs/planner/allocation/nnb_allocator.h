#pragma once
// Nearest-neighbour baseline (paper V, "NNB"): every UAV gets the one cluster maximising
// f_uv from its start node, never two UAVs on one cluster. Conflicts resolve greedily: the
// (UAV, cluster) pair of highest utility is fixed first. Pairs with f_uv = 0 (unreachable or
// no gain) are never assigned, so a UAV may get nothing.

#include "gs/planner/allocation/allocator.h"

namespace gs::planner::allocation {

class NnbAllocator final : public Allocator {
 public:
  std::string_view name() const override { return "nnb"; }
  Allocation allocate(const ClusterGraph& graph, std::span<const int> uavs,
                      std::span<const int> excluded = {}) const override;
};

}  // namespace gs::planner::allocation
