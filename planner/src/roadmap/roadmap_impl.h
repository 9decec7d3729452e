#pragma once
// Roadmap's state (internal): the vertices and edges, their lazily checked validity, the
// round's query overlay and the compacted search graph. roadmap.cpp builds and maintains it,
// roadmap_search.cpp searches it.

#include "gs/planner/roadmap/roadmap.h"
#include "roadmap/lazy_prm_star_graph.h"
#include "roadmap/roadmap_detail.h"

#include <ompl/base/SpaceInformation.h>

#include <atomic>
#include <memory>
#include <random>
#include <span>
#include <vector>

namespace gs::planner {
// Included by the roadmap's own sources only, which all read detail's flags and edge types.
using namespace detail;

struct Roadmap::Impl {
  const PlannerMap* map = nullptr;
  ompl::base::SpaceInformationPtr si;
  std::shared_ptr<detail::LazyPrmStarGraph> prm;
  std::mt19937_64 rng;

  // Vertices: milestones [0, num_milestones), then the round's queries.
  std::vector<Eigen::Vector3d> position;
  std::vector<const ompl::base::State*> state;
  AtomicFlags vertex_validity;
  std::size_t num_milestones = 0;
  std::vector<ompl::base::State*> query_states;  // owned here
  std::vector<double> exempt_radius;             // per vertex (0 for milestones)

  std::vector<Edge> edges;  // milestone-milestone (persistent)
  AtomicFlags edge_validity;
  std::vector<std::vector<Adjacent>> adjacency;  // per milestone

  std::vector<Edge> query_edges;  // edges touching a query (per round)
  AtomicFlags query_edge_validity;
  std::vector<std::vector<Adjacent>> query_adjacency;  // per vertex

  Grid milestone_grid;
  Grid query_grid;
  std::size_t last_invalidated = 0;
  Aabb sampled;  // the region sampled to the density target so far (sample_observed_only)
  bool sampled_any = false;
  // Milestones grow() sampled: the density target counts these only, so that a region the
  // roadmap grows into later gets as many as the first one, however many densify() added.
  std::size_t num_uniform = 0;

  bool vertexValid(std::uint32_t v) const {
    auto& flag = vertex_validity[v];
    std::uint8_t s = flag.load(std::memory_order_relaxed);
    if (s == kUnknown) {
      s = si->isValid(state[v]) ? kValid : kInvalid;
      flag.store(s, std::memory_order_relaxed);
    }
    return s == kValid;
  }

  // Concurrent searches may validate the same edge twice; both compute the same answer, and the
  // flag is atomic, so the race is benign.
  bool edgeValid(std::uint32_t edge_id) const {
    const bool overlay = (edge_id & kOverlayBit) != 0;
    const std::uint32_t i = edge_id & ~kOverlayBit;
    const Edge& e = overlay ? query_edges[i] : edges[i];
    auto& flag = overlay ? query_edge_validity[i] : edge_validity[i];
    std::uint8_t s = flag.load(std::memory_order_relaxed);
    if (s == kUnknown) {
      bool ok;
      if (exempt_radius[e.a] > 0.0 || exempt_radius[e.b] > 0.0) {
        ok = segmentFree(e.a, e.b, {});
      } else {
        ok = vertexValid(e.a) && vertexValid(e.b) && si->checkMotion(state[e.a], state[e.b]);
      }
      s = ok ? kValid : kInvalid;
      flag.store(s, std::memory_order_relaxed);
    }
    return s == kValid;
  }

  // Dense check of the segment between two vertices (or any two points), honouring the exempt
  // spheres around UAV query vertices, and the dynamic obstacles.
  bool segmentFree(std::uint32_t a, std::uint32_t b,
                   std::span<const SphereObstacle> obstacles) const {
    return pointsFree(position[a], position[b], exempt_radius[a], exempt_radius[b], obstacles);
  }
  bool pointsFree(const Eigen::Vector3d& pa, const Eigen::Vector3d& pb, double ra, double rb,
                  std::span<const SphereObstacle> obstacles) const {
    if (!clearOfObstacles(pa, pb, obstacles)) return false;
    if (ra <= 0.0 && rb <= 0.0) return isSegmentFree(*map, pa, pb);
    const double length = (pb - pa).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / map->motionResolution())));
    // Near a UAV unknown space is not held against it, but surface it has seen is: the
    // collision radius from it, or, for a UAV already nearer (the surface was seen late), no
    // nearer than it is now.
    const double r = map->collisionRadius();
    const double clear_a = ra > 0.0 ? std::min(r, map->seenSurfaceDistance(pa, r)) - 1e-6 : r;
    const double clear_b = rb > 0.0 ? std::min(r, map->seenSurfaceDistance(pb, r)) - 1e-6 : r;
    for (int i = 0; i <= n; ++i) {
      const double t = static_cast<double>(i) / n;
      const Eigen::Vector3d p = pa + t * (pb - pa);
      const bool near_a = t * length < ra, near_b = (1.0 - t) * length < rb;
      if (near_a || near_b) {
        const double need = near_a && near_b ? std::min(clear_a, clear_b)
                            : near_a         ? clear_a
                                             : clear_b;
        if (!map->isClearOfSeenSurface(p, need)) return false;
        continue;
      }
      if (!map->isPoseFree(p)) return false;
    }
    return true;
  }

  template <typename F>  // F(const Adjacent&)
  void forEachAdjacent(std::uint32_t v, F&& f) const {
    if (compact_fresh) {
      for (std::uint32_t k = compact_offset[v]; k < compact_offset[v + 1]; ++k) f(compact[k]);
      return;
    }
    if (v < num_milestones) {
      for (const Adjacent& a : adjacency[v]) f(a);
    }
    for (const Adjacent& a : query_adjacency[v]) f(a);
  }

  // Compacted search graph: the adjacency without what is already known to be invalid (most
  // milestones lie in unseen space, and each has dozens of star-strategy neighbours), in one
  // contiguous array. Stale as soon as vertices are added or validity is reset.
  std::vector<std::uint32_t> compact_offset;
  std::vector<Adjacent> compact;
  bool compact_fresh = false;

  void buildCompact() {
    const std::size_t n = position.size();
    compact_offset.assign(n + 1, 0);
    compact.clear();
    auto keep = [&](std::uint32_t v, const Adjacent& a) {
      const std::uint32_t i = a.edge & ~kOverlayBit;
      const auto& flag = (a.edge & kOverlayBit) ? query_edge_validity[i] : edge_validity[i];
      return flag.load() != kInvalid && vertex_validity[a.to].load() != kInvalid &&
             vertex_validity[v].load() != kInvalid;
    };
    for (std::uint32_t v = 0; v < n; ++v) {
      compact_offset[v] = static_cast<std::uint32_t>(compact.size());
      if (v < num_milestones) {
        for (const Adjacent& a : adjacency[v])
          if (keep(v, a)) compact.push_back(a);
      }
      for (const Adjacent& a : query_adjacency[v])
        if (keep(v, a)) compact.push_back(a);
    }
    compact_offset[n] = static_cast<std::uint32_t>(compact.size());
    compact_fresh = true;
  }

  std::uint32_t addMilestone(const Eigen::Vector3d& p) {
    compact_fresh = false;
    std::vector<std::uint32_t> neighbours;
    const ompl::base::State* s = nullptr;
    const std::uint32_t id = prm->add(p, &neighbours, &s);
    position.push_back(p);
    state.push_back(s);
    exempt_radius.push_back(0.0);
    vertex_validity.emplace_back(kUnknown);
    adjacency.emplace_back();
    query_adjacency.emplace_back();
    for (std::uint32_t n : neighbours) {
      const auto e = static_cast<std::uint32_t>(edges.size());
      edges.push_back({id, n, (p - position[n]).norm()});
      edge_validity.emplace_back(kUnknown);
      adjacency[id].push_back({n, e, edges.back().length});
      adjacency[n].push_back({id, e, edges.back().length});
    }
    milestone_grid[cellOf(p, kGridCell)].push_back(id);
    num_milestones = position.size();
    return id;
  }

  void clearQueries() {
    compact_fresh = false;
    for (ompl::base::State* s : query_states) si->freeState(s);
    query_states.clear();
    position.resize(num_milestones);
    state.resize(num_milestones);
    exempt_radius.resize(num_milestones);
    while (vertex_validity.size() > num_milestones) vertex_validity.pop_back();
    query_edges.clear();
    query_edge_validity.clear();
    query_adjacency.assign(num_milestones, {});
    query_grid.clear();
  }

  void addQueryEdge(std::uint32_t a, std::uint32_t b) {
    compact_fresh = false;
    const auto e = static_cast<std::uint32_t>(query_edges.size()) | kOverlayBit;
    query_edges.push_back({a, b, (position[a] - position[b]).norm()});
    query_edge_validity.emplace_back(kUnknown);
    query_adjacency[a].push_back({b, e, query_edges.back().length});
    query_adjacency[b].push_back({a, e, query_edges.back().length});
  }
};

}  // namespace gs::planner
