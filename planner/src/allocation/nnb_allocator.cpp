#include "gs/planner/allocation/nnb_allocator.h"

namespace gs::planner::allocation {

Allocation NnbAllocator::allocate(const ClusterGraph& graph, std::span<const int> uavs,
                                  std::span<const int> excluded) const {
  std::vector<char> available = checkAllocationRequest(graph, uavs, excluded);
  Allocation out;
  for (int k : uavs) out.assignments.push_back({k, {}, 0.0});
  std::vector<char> done(uavs.size(), 0);
  for (std::size_t round = 0; round < uavs.size(); ++round) {
    double best = 0.0;
    int best_i = -1, best_v = -1;
    for (std::size_t i = 0; i < uavs.size(); ++i) {
      if (done[i]) continue;
      const int from = graph.uavNode(uavs[i]);
      for (int v = 0; v < graph.num_clusters; ++v) {
        if (!available[static_cast<std::size_t>(v)]) continue;
        const double f = graph.utility(from, v);
        if (f > best) best = f, best_i = static_cast<int>(i), best_v = v;
      }
    }
    if (best_i < 0) break;
    done[static_cast<std::size_t>(best_i)] = 1;
    available[static_cast<std::size_t>(best_v)] = 0;
    out.assignments[static_cast<std::size_t>(best_i)].clusters = {best_v};
    out.assignments[static_cast<std::size_t>(best_i)].utility = best;
  }
  return out;
}

}  // namespace gs::planner::allocation
