// Roadmap's searches: Dijkstra over the lazily validated graph (from query sets, bounded, or
// until targets settle) and the obstacle-aware path with its shortcut and final re-check.
#include "gs/planner/roadmap/roadmap.h"

#include "roadmap/roadmap_impl.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <vector>

namespace gs::planner {

SearchResult Roadmap::search(std::span<const QueryId> sources, double max_distance) const {
  return searchTargets(sources, {}, max_distance);
}

SearchResult Roadmap::searchTargets(std::span<const QueryId> sources,
                                    std::span<const QueryId> targets, double max_distance) const {
  return searchImpl(sources, targets, {}, max_distance);
}

SearchResult Roadmap::searchNearestOfGroups(std::span<const QueryId> sources,
                                            std::span<const QueryId> targets,
                                            std::span<const std::uint32_t> target_group) const {
  if (target_group.size() != targets.size()) {
    SearchResult none;
    none.query_distance.assign(numQueries(), kUnreachable);
    none.query_origin.assign(numQueries(), 0);
    return none;
  }
  return searchImpl(sources, targets, target_group, kUnreachable);
}

SearchResult Roadmap::searchImpl(std::span<const QueryId> sources, std::span<const QueryId> targets,
                                 std::span<const std::uint32_t> target_group,
                                 double max_distance) const {
  SearchResult result;
  const Impl& m = *impl_;
  const std::size_t nq = numQueries();
  result.query_distance.assign(nq, kUnreachable);
  result.query_origin.assign(nq, 0);
  if (!status_.ok()) return result;
  const std::size_t n = m.position.size();
  // Reused per thread: a bounded search touches few vertices, so resetting only those keeps
  // thousands of small searches cheap.
  thread_local std::vector<double> dist;
  thread_local std::vector<std::uint32_t> origin;
  thread_local std::vector<std::uint32_t> touched;
  if (dist.size() < n) {
    dist.assign(n, kUnreachable);
    origin.assign(n, 0);
  }
  touched.clear();
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  for (QueryId q : sources) {
    if (q >= nq) continue;
    const auto v = static_cast<std::uint32_t>(m.num_milestones + q);
    dist[v] = 0.0;
    origin[v] = q;
    touched.push_back(v);
    heap.emplace(0.0, v);
  }
  thread_local std::vector<std::uint8_t> is_target;
  if (is_target.size() < nq) is_target.assign(nq, 0);
  std::size_t targets_left = 0;
  for (QueryId t : targets) {
    if (t < nq && !is_target[t]) {
      is_target[t] = 1;
      ++targets_left;
    }
  }
  const bool grouped = !target_group.empty();
  const bool stop_on_targets = targets_left > 0 && !grouped;
  // Grouped: per query its group (+1; 0 = not a target), and whether a group was reached.
  thread_local std::vector<std::uint32_t> group_of;
  std::vector<std::uint8_t> group_reached;
  std::size_t groups_left = 0;
  if (grouped) {
    if (group_of.size() < nq) group_of.assign(nq, 0);
    for (std::size_t i = 0; i < targets.size(); ++i) {
      if (targets[i] >= nq) continue;
      group_of[targets[i]] = target_group[i] + 1;
      if (target_group[i] >= group_reached.size()) group_reached.resize(target_group[i] + 1, 1);
      if (group_reached[target_group[i]]) ++groups_left;
      group_reached[target_group[i]] = 0;
    }
  }
  double stop_beyond = grouped && groups_left == 0 ? 0.0 : kUnreachable;
  while (!heap.empty()) {
    const double d = heap.top().first;
    const std::uint32_t v = heap.top().second;
    // Past the distance at which the last group was reached: every vertex at that distance
    // (ties included) is settled.
    if (d > stop_beyond) break;
    heap.pop();
    if (d > dist[v]) continue;
    if (d > max_distance) break;
    if (v >= m.num_milestones) {
      const std::size_t q = v - m.num_milestones;
      result.query_distance[q] = d;
      result.query_origin[q] = origin[v];
      if (stop_on_targets && is_target[q] && --targets_left == 0) break;
      if (grouped && group_of[q] != 0 && !group_reached[group_of[q] - 1]) {
        group_reached[group_of[q] - 1] = 1;
        if (--groups_left == 0) stop_beyond = d;
      }
    }
    m.forEachAdjacent(v, [&](const Adjacent& a) {
      const double nd = d + a.length;
      if (nd >= dist[a.to] || nd > max_distance) return;
      // A known-invalid end vertex rules the edge out without touching the edge's flag.
      if (m.vertex_validity[a.to].load(std::memory_order_relaxed) == kInvalid) return;
      if (!m.edgeValid(a.edge)) return;
      if (dist[a.to] == kUnreachable) touched.push_back(a.to);
      dist[a.to] = nd;
      origin[a.to] = origin[v];
      heap.emplace(nd, a.to);
    });
  }
  for (std::uint32_t v : touched) dist[v] = kUnreachable;
  for (QueryId t : targets) {
    if (t < nq) is_target[t] = 0;
    if (grouped && t < nq) group_of[t] = 0;
  }
  return result;
}

Status Roadmap::findPath(QueryId from, QueryId to, std::span<const SphereObstacle> obstacles,
                         RoadmapPath* path) const {
  if (!status_.ok()) return status_;
  const Impl& m = *impl_;
  const std::size_t nq = numQueries();
  if (from >= nq || to >= nq)
    return Status::error(ErrorCode::kBadArgument, "roadmap: unknown query id");
  for (const auto& o : obstacles) {
    if (!isFinite(o.center_W) || !std::isfinite(o.radius))
      return Status::error(ErrorCode::kBadArgument, "roadmap: obstacle is not finite");
  }
  const std::size_t n = m.position.size();
  const auto src = static_cast<std::uint32_t>(m.num_milestones + from);
  const auto dst = static_cast<std::uint32_t>(m.num_milestones + to);
  std::vector<double> dist(n, kUnreachable);
  std::vector<std::uint32_t> prev(n, UINT32_MAX);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  dist[src] = 0.0;
  heap.emplace(0.0, src);
  while (!heap.empty()) {
    const double d = heap.top().first;
    const std::uint32_t v = heap.top().second;
    heap.pop();
    if (d > dist[v]) continue;
    if (v == dst) break;
    m.forEachAdjacent(v, [&](const Adjacent& a) {
      const double nd = d + a.length;
      if (nd >= dist[a.to]) return;
      // A known-invalid end vertex rules the edge out without touching the edge's flag.
      if (m.vertex_validity[a.to].load(std::memory_order_relaxed) == kInvalid) return;
      if (!m.edgeValid(a.edge)) return;
      if (!obstacles.empty() && !m.segmentFree(v, a.to, obstacles)) return;
      dist[a.to] = nd;
      prev[a.to] = v;
      heap.emplace(nd, a.to);
    });
  }
  if (!std::isfinite(dist[dst])) {
    return Status::error(ErrorCode::kBadPose,
                         "roadmap: no collision-free path between the queries");
  }
  std::vector<Eigen::Vector3d> raw;
  for (std::uint32_t v = dst; v != UINT32_MAX; v = prev[v]) raw.push_back(m.position[v]);
  std::reverse(raw.begin(), raw.end());

  const double ra = m.exempt_radius[src], rb = m.exempt_radius[dst];
  const Eigen::Vector3d start = m.position[src], goal = m.position[dst];
  auto segmentOk = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return m.pointsFree(a, b, a == start ? ra : 0.0, b == goal ? rb : 0.0, obstacles);
  };
  // Greedy shortcut: from each kept waypoint jump to the farthest one in direct, free sight.
  RoadmapPath out;
  out.graph_length = dist[dst];
  out.waypoints_W.push_back(raw.front());
  std::size_t i = 0;
  while (i + 1 < raw.size()) {
    std::size_t j = raw.size() - 1;
    while (j > i + 1 && !segmentOk(raw[i], raw[j])) --j;
    out.waypoints_W.push_back(raw[j]);
    i = j;
  }
  // Final dense re-check of what the UAV will fly (the graph edges were cached validity).
  for (std::size_t k = 0; k + 1 < out.waypoints_W.size(); ++k) {
    if (!segmentOk(out.waypoints_W[k], out.waypoints_W[k + 1])) {
      return Status::error(ErrorCode::kBadPose,
                           "roadmap: path failed the final collision re-check");
    }
    out.length += (out.waypoints_W[k + 1] - out.waypoints_W[k]).norm();
  }
  *path = std::move(out);
  return Status::success();
}

}  // namespace gs::planner
