#include "gs/planner/allocation/cluster_graph.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gs::planner::allocation {

ClusterGraph ClusterGraph::sized(int clusters, int uavs) {
  if (clusters < 0 || uavs < 0)
    throw std::invalid_argument("ClusterGraph::sized: negative cluster or UAV count");
  ClusterGraph g;
  g.num_clusters = clusters;
  g.num_uavs = uavs;
  g.gain.assign(static_cast<std::size_t>(clusters), 0.0);
  const auto cells = static_cast<std::size_t>(clusters + uavs) * static_cast<std::size_t>(clusters);
  g.inter_length.assign(cells, 0.0);
  g.intra_length.assign(cells, 0.0);
  return g;
}

void ClusterGraph::setIntra(int to, double length) {
  for (int from = 0; from < numNodes(); ++from) intra(from, to) = length;
}

double ClusterGraph::utility(int from, int to) const {
  const double d_inter = inter(from, to), d_intra = intra(from, to);
  if (!std::isfinite(d_inter) || !std::isfinite(d_intra)) return 0.0;
  return gain[static_cast<std::size_t>(to)] * std::exp(-lambda_tc * d_inter - lambda_ic * d_intra);
}

void ClusterGraph::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("ClusterGraph: " + what); };
  if (num_clusters < 0 || num_uavs < 0) fail("negative cluster or UAV count");
  const auto cells = static_cast<std::size_t>(numNodes()) * static_cast<std::size_t>(num_clusters);
  if (gain.size() != static_cast<std::size_t>(num_clusters))
    fail("gain has " + std::to_string(gain.size()) + " entries, expected " +
         std::to_string(num_clusters));
  if (inter_length.size() != cells) fail("inter_length size does not match (M + N) x M");
  if (intra_length.size() != cells) fail("intra_length size does not match (M + N) x M");
  for (std::size_t i = 0; i < gain.size(); ++i)
    if (!std::isfinite(gain[i]) || gain[i] < 0.0)
      fail("gain of cluster " + std::to_string(i) + " is negative or not finite");
  for (std::size_t i = 0; i < cells; ++i) {
    if (std::isnan(inter_length[i]) || inter_length[i] < 0.0)
      fail("inter_length entry " + std::to_string(i) + " is negative or NaN");
    if (std::isnan(intra_length[i]) || intra_length[i] < 0.0)
      fail("intra_length entry " + std::to_string(i) + " is negative or NaN");
  }
  if (!(lambda_tc >= 0.0) || !std::isfinite(lambda_tc)) fail("lambda_tc must be >= 0");
  if (!(lambda_ic >= 0.0) || !std::isfinite(lambda_ic)) fail("lambda_ic must be >= 0");
}

}  // namespace gs::planner::allocation
