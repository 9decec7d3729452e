#include "gs/planner/clustering/clustering.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace gs::planner {
namespace {

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // smallest index is the root
  }
};

}  // namespace

Status validate(const ClusteringConfig& c) {
  if (!(c.d_v > 0.0) || !(c.d_v_max >= c.d_v) || !(c.d_v_step > 0.0) || !std::isfinite(c.d_v_max))
    return Status::error(ErrorCode::kBadArgument,
                         "clustering: need 0 < d_v <= d_v_max (finite) and d_v_step > 0");
  return Status::success();
}

PoseNeighbourhood poseNeighbourhood(const Roadmap& roadmap, std::span<const QueryId> pose_queries,
                                    double max_distance, const ParallelFor& parallel_for) {
  PoseNeighbourhood out(pose_queries.size());
  // Map query ids back to pose indices.
  std::vector<std::int64_t> pose_of(roadmap.numQueries(), -1);
  for (std::size_t i = 0; i < pose_queries.size(); ++i) {
    if (pose_queries[i] < pose_of.size()) pose_of[pose_queries[i]] = static_cast<std::int64_t>(i);
  }
  runParallel(parallel_for, pose_queries.size(), [&](std::size_t i) {
    if (pose_queries[i] >= pose_of.size()) return;
    const QueryId src[1] = {pose_queries[i]};
    const SearchResult r = roadmap.search(src, max_distance);
    for (std::size_t q = 0; q < r.query_distance.size(); ++q) {
      const double d = r.query_distance[q];
      if (pose_of[q] < 0 || static_cast<std::size_t>(pose_of[q]) == i || !(d <= max_distance))
        continue;
      out[i].push_back({static_cast<std::uint32_t>(pose_of[q]), d});
    }
    std::sort(out[i].begin(), out[i].end(), [](const PoseNeighbour& a, const PoseNeighbour& b) {
      return a.distance != b.distance ? a.distance < b.distance : a.pose < b.pose;
    });
  });
  return out;
}

ClusteringResult clusterPoses(const PoseNeighbourhood& neighbourhood,
                              const ClusteringConfig& config, std::span<const double> priority) {
  ClusteringResult result;
  result.status = validate(config);
  if (!result.status.ok()) return result;
  const std::size_t n = neighbourhood.size();
  if (!priority.empty() && priority.size() != n) {
    result.status = Status::error(ErrorCode::kBadArgument, "clustering: one priority per pose");
    return result;
  }
  UnionFind uf(n);
  if (config.mode == ClusteringConfig::Mode::kSingleLinkage) {
    for (std::size_t i = 0; i < n; ++i) {
      for (const PoseNeighbour& nb : neighbourhood[i]) {
        if (nb.pose < n && nb.distance < config.d_v)
          uf.unite(static_cast<std::uint32_t>(i), nb.pose);
      }
    }
  } else {
    std::vector<std::uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    if (!priority.empty()) {
      std::stable_sort(order.begin(), order.end(),
                       [&](std::uint32_t a, std::uint32_t b) { return priority[a] > priority[b]; });
    }
    std::vector<bool> taken(n, false);
    for (std::uint32_t seed : order) {
      if (taken[seed]) continue;
      taken[seed] = true;
      for (const PoseNeighbour& nb : neighbourhood[seed]) {
        if (nb.distance >= config.d_v) break;  // sorted by distance
        if (nb.pose < n && !taken[nb.pose]) {
          taken[nb.pose] = true;
          uf.unite(seed, nb.pose);
        }
      }
    }
  }
  std::vector<std::size_t> size(n, 0);
  for (std::size_t i = 0; i < n; ++i) ++size[uf.find(static_cast<std::uint32_t>(i))];
  // Isolated poses: grow d_v step by step; the first radius that finds a neighbour decides. The
  // neighbour lists are sorted, so that is the nearest neighbour if it lies within d_v_max.
  std::vector<std::uint32_t> isolated;
  for (std::size_t i = 0; i < n; ++i) {
    if (size[uf.find(static_cast<std::uint32_t>(i))] == 1)
      isolated.push_back(static_cast<std::uint32_t>(i));
  }
  for (std::uint32_t i : isolated) {
    if (neighbourhood[i].empty()) continue;
    const PoseNeighbour& nearest = neighbourhood[i].front();
    for (double d = config.d_v + config.d_v_step; d < config.d_v_max + config.d_v_step;
         d += config.d_v_step) {
      if (nearest.distance < std::min(d, config.d_v_max)) {
        uf.unite(i, nearest.pose);
        ++result.grown;
        break;
      }
    }
  }
  result.cluster_of.assign(n, -1);
  std::vector<int> id_of_root(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t r = uf.find(static_cast<std::uint32_t>(i));
    if (id_of_root[r] < 0) {
      id_of_root[r] = static_cast<int>(result.clusters.size());
      result.clusters.emplace_back();
    }
    result.cluster_of[i] = id_of_root[r];
    result.clusters[id_of_root[r]].push_back(static_cast<std::uint32_t>(i));
  }
  return result;
}

}  // namespace gs::planner
