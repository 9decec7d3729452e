#include "gs/planner/allocation/allocator.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace gs::planner::allocation {

double Allocation::totalUtility() const {
  double sum = 0.0;
  for (const auto& a : assignments) sum += a.utility;
  return sum;
}

std::vector<int> Allocation::owners(int num_clusters) const {
  std::vector<int> owner(static_cast<std::size_t>(num_clusters), -1);
  for (const auto& a : assignments)
    for (int v : a.clusters)
      if (v >= 0 && v < num_clusters) owner[static_cast<std::size_t>(v)] = a.uav;
  return owner;
}

std::vector<char> checkAllocationRequest(const ClusterGraph& graph, std::span<const int> uavs,
                                         std::span<const int> excluded) {
  graph.validate();
  std::vector<char> seen(static_cast<std::size_t>(graph.num_uavs), 0);
  for (int k : uavs) {
    if (k < 0 || k >= graph.num_uavs)
      throw std::invalid_argument("allocate: UAV index " + std::to_string(k) + " out of range");
    if (seen[static_cast<std::size_t>(k)])
      throw std::invalid_argument("allocate: UAV " + std::to_string(k) + " requested twice");
    seen[static_cast<std::size_t>(k)] = 1;
  }
  std::vector<char> available(static_cast<std::size_t>(graph.num_clusters), 1);
  for (int v : excluded) {
    if (v < 0 || v >= graph.num_clusters)
      throw std::invalid_argument("allocate: excluded cluster " + std::to_string(v) +
                                  " out of range");
    available[static_cast<std::size_t>(v)] = 0;
  }
  return available;
}

Allocation allocateFor(const Allocator& allocator, const ClusterGraph& graph,
                       std::span<const int> asking, bool whole_fleet) {
  if (!whole_fleet || static_cast<int>(asking.size()) >= graph.num_uavs)
    return allocator.allocate(graph, asking);
  checkAllocationRequest(graph, asking, {});
  std::vector<int> everyone(static_cast<std::size_t>(graph.num_uavs));
  std::iota(everyone.begin(), everyone.end(), 0);
  const Allocation fleet = allocator.allocate(graph, everyone);
  Allocation out;
  for (int k : asking) {
    out.assignments.push_back(fleet.assignments[static_cast<std::size_t>(k)]);
    if (out.assignments.back().clusters.empty()) return allocator.allocate(graph, asking);
  }
  return out;
}

void leadWithBestUtility(const ClusterGraph& graph, Allocation& allocation) {
  for (UavAssignment& a : allocation.assignments) {
    if (a.uav < 0 || a.uav >= graph.num_uavs)
      throw std::invalid_argument("leadWithBestUtility: UAV index " + std::to_string(a.uav) +
                                  " out of range");
    for (int v : a.clusters)
      if (v < 0 || v >= graph.num_clusters)
        throw std::invalid_argument("leadWithBestUtility: cluster " + std::to_string(v) +
                                    " out of range");
    if (a.clusters.size() < 2) continue;
    const int from = graph.uavNode(a.uav);
    auto best = a.clusters.begin();
    for (auto it = a.clusters.begin() + 1; it != a.clusters.end(); ++it)
      if (graph.utility(from, *it) > graph.utility(from, *best)) best = it;
    std::rotate(a.clusters.begin(), best, best + 1);
    a.utility = sequenceUtility(graph, a.uav, a.clusters);
  }
}

double sequenceUtility(const ClusterGraph& graph, int uav, std::span<const int> clusters) {
  double sum = 0.0;
  int from = graph.uavNode(uav);
  for (int v : clusters) {
    sum += graph.utility(from, v);
    from = v;
  }
  return sum;
}

}  // namespace gs::planner::allocation
