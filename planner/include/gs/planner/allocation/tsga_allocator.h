#pragma once
// TSP-Greedy Allocation (paper Algorithm 1). Clusters, in descending gain, each go to the UAV k
// maximising maxATSP(U^k ∪ v) − p^k. Evaluating U^k ∪ v warm-starts from U^k's tour: v is put
// where cheapest insertion says, then local search runs from the nodes around it (no kicks).
// The winner's tour is then refined with double-bridge kicks, and each final tour gets a
// longer full solve. With one UAV this is the single-UAV planner: maxATSP(U).

#include <cstdint>

#include "gs/planner/allocation/allocator.h"
#include "gs/planner/common.h"

namespace gs::planner::allocation {

struct TsgaConfig {
  int candidate_kicks = 0;  // kicks when scoring U^k ∪ v (insertion + local search only)
  int commit_kicks = 20;    // kicks refining the winner's tour after each assignment
  int final_kicks = 200;    // kicks of the last full solve of every UAV's tour
  int neighbours = 8;
  std::uint64_t seed = 1;
  // Runs the final solves (two per UAV) concurrently; each solve's seed is fixed by its place
  // in the sequence, so the allocation is the same for any thread count. Empty: serially.
  ParallelFor parallel_for;
};

class TsgaAllocator final : public Allocator {
 public:
  explicit TsgaAllocator(TsgaConfig config = {}) : config_(config) {}
  std::string_view name() const override { return "tsga"; }
  Allocation allocate(const ClusterGraph& graph, std::span<const int> uavs,
                      std::span<const int> excluded = {}) const override;
  const TsgaConfig& config() const { return config_; }

 private:
  TsgaConfig config_;
};

}  // namespace gs::planner::allocation
