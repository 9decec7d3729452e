#pragma once
// The abstract cluster graph the allocators work on (paper IV-C, eq. 2–3): numbers only, filled
// by the planner from the roadmap. Nodes are the clusters 0..M-1 followed by one start node per
// UAV (M + k); every edge goes from a node to a cluster.

#include <cstddef>
#include <vector>

namespace gs::planner::allocation {

struct ClusterGraph {
  int num_clusters = 0;
  int num_uavs = 0;
  std::vector<double> gain;  // g(v) = |C_v| / |C|, per cluster
  // d(τ_k^l): path length from node `from` to the entry pose of cluster `to` (the pose of `to`
  // closest by path); +inf when unreachable. Row-major [(M + N) x M].
  std::vector<double> inter_length;
  // d(τ_l^m): the open intra-cluster path through every pose of `to` from that entry pose, so
  // it too depends on `from`. Same layout.
  std::vector<double> intra_length;
  double lambda_tc = 0.3;   // inter-cluster penalty (Table I's first λ)
  double lambda_ic = 0.03;  // intra-cluster penalty

  // Zero gains and lengths, sized for `clusters` and `uavs`.
  static ClusterGraph sized(int clusters, int uavs);

  int numNodes() const { return num_clusters + num_uavs; }
  int uavNode(int k) const { return num_clusters + k; }
  double& inter(int from, int to) { return inter_length[index(from, to)]; }
  double inter(int from, int to) const { return inter_length[index(from, to)]; }
  double& intra(int from, int to) { return intra_length[index(from, to)]; }
  double intra(int from, int to) const { return intra_length[index(from, to)]; }
  // The same intra-cluster length whichever node `to` is entered from.
  void setIntra(int to, double length);

  // f_uv = g(v) exp(-λ_tc d(τ_k^l) - λ_ic d(τ_l^m)) (eq. 3); 0 for an unreachable cluster.
  double utility(int from, int to) const;

  // Throws std::invalid_argument naming the first inconsistent field (sizes, NaN, negative
  // lengths or gains, negative λ).
  void validate() const;

 private:
  std::size_t index(int from, int to) const {
    return static_cast<std::size_t>(from) * static_cast<std::size_t>(num_clusters) +
           static_cast<std::size_t>(to);
  }
};

}  // namespace gs::planner::allocation
