// Roadmap: an OMPL Lazy PRM* roadmap in R³ over the mission bounds, kept across planning rounds.
//
// Milestones are sampled uniformly (own seeded RNG, so a seed gives the same roadmap) and
// connected by OMPL's LazyPRMstar (k-nearest "star" strategy, k = e(1+1/d)·log n), without any
// collision check at insertion. Validity of milestones and edges is decided lazily, the first time
// a graph search needs them, and cached; the cache is reset only where the map changed
// (invalidate()). Per round, query vertices (viewpoints, UAV positions) are overlaid on the
// roadmap: each connects to its nearest milestones and to the other queries within a radius.
// Distances come from (multi-source) Dijkstra searches over this graph, safe to run in parallel.
#pragma once

#include "gs/mapping/types.h"
#include "gs/planner/common.h"
#include "gs/planner/map_view.h"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

namespace gs::planner {

using QueryId = std::uint32_t;
inline constexpr double kUnreachable = std::numeric_limits<double>::infinity();

// A dynamic obstacle for the final path check: another UAV's sphere.
struct SphereObstacle {
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  double radius = 0.0;  // obstacle radius plus the own collision radius
};

struct RoadmapPath {
  std::vector<Eigen::Vector3d> waypoints_W;  // from start to goal, shortcut and re-checked
  double length = 0.0;                       // [m]
  double graph_length = 0.0;                 // [m] length on the roadmap before shortcutting
};

// Result of one (multi-source) search over the round's graph.
struct SearchResult {
  std::vector<double> query_distance;  // per QueryId; kUnreachable if not reached
  std::vector<QueryId> query_origin;   // per QueryId: the source it was reached from
};

struct RoadmapStats {
  std::size_t milestones = 0;
  std::size_t edges = 0;
  std::size_t queries = 0;
  std::size_t query_edges = 0;
  std::size_t validated_vertices = 0;  // validity decided so far (cache entries not unknown)
  std::size_t validated_edges = 0;
  std::size_t invalidated_edges = 0;  // reset by the last invalidate()
};

class Roadmap {
 public:
  struct Config {
    Aabb bounds;                      // sampling volume (mission bounds); must be finite
    std::uint64_t seed = 1;           // milestone sampler seed
    double milestone_density = 0.08;  // milestones per m³ to aim for (grow())
    std::size_t max_milestones = 30000;
    int query_milestone_neighbours = 8;   // milestones each query connects to
    double query_milestone_radius = 8.0;  // [m] ... at most this far
    double query_query_radius = 6.0;      // [m] queries within this connect directly,
    int query_query_neighbours = 12;      // ... to at most this many (nearest first)
    int min_free_neighbours = 3;          // densify() target around each point
    double densify_radius = 3.0;          // [m]
    int densify_samples = 12;             // extra milestones tried per sparse point
    double invalidation_margin = 2.5;     // [m] how far a map change can flip validity
    // Sample only where the map has observed something (PlannerMap::observedBounds, grown by
    // sample_margin), growing with it: a milestone in never-observed space is invalid until it
    // is seen, and spread over vast bounds at the density target (or max_milestones) the
    // roadmap would be too sparse where the structure is and costly everywhere else.
    bool sample_observed_only = true;
    double sample_margin = 4.0;  // [m]
  };

  // map is not owned; it must outlive the roadmap (its contents may change between rounds:
  // report the changed blocks with invalidate()).
  Roadmap(const PlannerMap* map, const Config& config);
  ~Roadmap();
  Roadmap(const Roadmap&) = delete;
  Roadmap& operator=(const Roadmap&) = delete;

  // Validates the config (finite, non-empty bounds; positive radii). Other calls fail on a
  // roadmap whose status is not ok.
  const Status& status() const { return status_; }
  const Config& config() const { return config_; }

  // Adds uniform milestones until the density target (or max_milestones) is reached over the
  // sampled region (the bounds, or what the map has observed: sample_observed_only), at most
  // max_new per call. When the region grows, new milestones go to its new part only, so the
  // density stays uniform. Clears the queries (milestones must precede queries in a round).
  std::size_t grow(std::size_t max_new = std::numeric_limits<std::size_t>::max());
  // Adds milestones near points with fewer than min_free_neighbours free milestones within
  // densify_radius (narrow passages near the surface). Clears the queries.
  std::size_t densify(std::span<const Eigen::Vector3d> points_W);

  // The map changed inside these blocks (block side block_size [m]): forget the validity of
  // every milestone and edge within invalidation_margin of them. Cheap: no check is re-run
  // until a search needs it.
  void invalidate(std::span<const mapping::BlockIndex> changed_blocks, double block_size);
  void invalidateAll();

  // Queries of the current round. addQuery fails (kBadArgument) for a non-finite point or one
  // outside the bounds, and (kBadPose) for a point that is not free, unless
  // options.exempt_radius > 0: a UAV's own position is physically free even where the map has
  // not seen it (behind the camera), so points within exempt_radius of it are not held to the
  // unknown-space rule; they must still keep the collision radius from every surface the map
  // has seen (PlannerMap::isClearOfSeenSurface), or no less than the UAV has now.
  struct QueryOptions {
    double exempt_radius = 0.0;  // [m]
  };
  void clearQueries();
  Status addQuery(const Eigen::Vector3d& p_W, QueryId* id, const QueryOptions& options);
  Status addQuery(const Eigen::Vector3d& p_W, QueryId* id) { return addQuery(p_W, id, {}); }
  std::size_t numQueries() const;
  Eigen::Vector3d queryPosition(QueryId id) const;

  // Rebuilds the search graph without the vertices and edges already known to be invalid, so
  // later searches relax far fewer edges. Call between search phases (e.g. after a first round
  // of searches validated the explored region); adding vertices or invalidating drops it.
  void compact();

  // Dijkstra from every source at once (distance 0), over lazily validated edges, settling
  // vertices up to max_distance. Thread-safe with respect to other searches.
  SearchResult search(std::span<const QueryId> sources, double max_distance = kUnreachable) const;
  // Same, but stops as soon as every query in `targets` is settled (others may be missing).
  SearchResult searchTargets(std::span<const QueryId> sources, std::span<const QueryId> targets,
                             double max_distance = kUnreachable) const;
  // Same, with the targets in groups (`target_group[i]` is `targets[i]`'s): stops once a target
  // of every group is settled and so is everything at that distance. Each group's nearest
  // targets then have their final distances and origins, exactly as a full search gives them;
  // farther targets may be missing. (Cluster links need only each cluster's nearest pose.)
  SearchResult searchNearestOfGroups(std::span<const QueryId> sources,
                                     std::span<const QueryId> targets,
                                     std::span<const std::uint32_t> target_group) const;

  // Shortest path on the roadmap avoiding `obstacles`, then greedily shortcut; every segment is
  // re-checked densely against the map and the obstacles. Fails with kBadArgument for bad ids
  // and with kBadPose when no collision-free path exists.
  Status findPath(QueryId from, QueryId to, std::span<const SphereObstacle> obstacles,
                  RoadmapPath* path) const;

  RoadmapStats stats() const;

 private:
  struct Impl;
  SearchResult searchImpl(std::span<const QueryId> sources, std::span<const QueryId> targets,
                          std::span<const std::uint32_t> target_group, double max_distance) const;
  const PlannerMap* map_;
  Config config_;
  Status status_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gs::planner
