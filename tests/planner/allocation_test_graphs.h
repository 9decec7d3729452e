#pragma once
// Cluster graphs with a geometric meaning for the allocation tests: clusters and UAV starts
// are points in the plane, inter-cluster lengths are Euclidean distances.

#include <cmath>
#include <utility>
#include <vector>

#include "exact_solvers.h"
#include "gs/planner/allocation/cluster_graph.h"

namespace gs::planner::test {

using Point = std::pair<double, double>;

inline allocation::ClusterGraph planarGraph(const std::vector<Point>& clusters,
                                            const std::vector<Point>& uavs,
                                            const std::vector<double>& gains,
                                            const std::vector<double>& intra) {
  const int m = static_cast<int>(clusters.size());
  auto g = allocation::ClusterGraph::sized(m, static_cast<int>(uavs.size()));
  g.gain = gains;
  for (int from = 0; from < g.numNodes(); ++from) {
    const Point p = from < m ? clusters[from] : uavs[from - m];
    for (int to = 0; to < m; ++to) {
      g.inter(from, to) =
          from == to ? 0.0
                     : std::hypot(p.first - clusters[to].first, p.second - clusters[to].second);
      g.intra(from, to) = intra[to];
    }
  }
  return g;
}

inline allocation::ClusterGraph randomGraph(int m, int n, TestRng& rng, double side = 60.0) {
  std::vector<Point> clusters, uavs;
  std::vector<double> gains, intra;
  for (int i = 0; i < m; ++i) {
    clusters.emplace_back(rng.uniform() * side, rng.uniform() * side);
    gains.push_back(0.01 + rng.uniform() / m);
    intra.push_back(rng.uniform() * 5.0);
  }
  for (int k = 0; k < n; ++k) uavs.emplace_back(side / 2 + k, 0.0);
  return planarGraph(clusters, uavs, gains, intra);
}

}  // namespace gs::planner::test
