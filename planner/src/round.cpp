#include "gs/planner/round.h"

#include "round_cache.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <string>

namespace gs::planner {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

std::vector<IseInput> makeIseInputs(const mapping::TsdfLayer& layer,
                                    std::span<const mapping::GlobalVoxelIndex> ise_voxels,
                                    int frontier_radius) {
  std::vector<IseInput> out;
  out.reserve(ise_voxels.size());
  for (const auto& v : ise_voxels) {
    IseInput in{v, layer.voxelCenter(v), mapping::iseViewDirection(layer, v)};
    if (frontier_radius > 0)
      in.frontier_W = mapping::iseFrontierDirection(layer, v, in.n_v, frontier_radius);
    out.push_back(in);
  }
  return out;
}

RoundPlanner::RoundPlanner(const PlannerMap* map, const RoundConfig& config)
    : map_(map), config_(config) {
  if (map_ == nullptr) {
    status_ = Status::error(ErrorCode::kBadArgument, "round: map is null");
  } else if (Status s = validate(config_.viewpoints); !s.ok()) {
    status_ = s;
  } else if (Status c = validate(config_.clustering); !c.ok()) {
    status_ = c;
  }
  roadmap_ = std::make_unique<Roadmap>(map_, config_.roadmap);
  if (status_.ok() && !roadmap_->status().ok()) status_ = roadmap_->status();
  if (status_.ok() && config_.reuse_between_rounds) {
    // Two voxels more than the poses' and the rays' own reach: a line of sight is traversed
    // voxel by voxel, so it reads voxels up to a diagonal beyond its end points.
    const double v = map_->voxelSize();
    RoundCache::Reach reach;
    reach.viewpoint = viewpointReach(config_.viewpoints) + map_->changeReach() + 2.0 * v;
    reach.gain = config_.viewpoints.camera.max_range + 2.0 * v;
    cache_ = std::make_unique<RoundCache>(reach);
  }
}

RoundPlanner::~RoundPlanner() = default;

const Status& RoundPlanner::status() const { return status_; }
const Roadmap& RoundPlanner::roadmap() const { return *roadmap_; }

Status RoundPlanner::addQuery(const Eigen::Vector3d& p_W, QueryId* id) {
  return roadmap_->addQuery(p_W, id);
}

void RoundPlanner::mapChanged(std::span<const mapping::BlockIndex> blocks, double block_size) {
  roadmap_->invalidate(blocks, block_size);
  if (cache_) cache_->mapChanged(blocks, block_size);
}

RoundResult RoundPlanner::run(std::span<const IseInput> ises, std::span<const UavState> uavs,
                              const ParallelFor& parallel_for) {
  RoundResult r;
  const auto t_start = Clock::now();
  if (!status_.ok()) {
    r.status = status_;
    return r;
  }
  if (uavs.empty()) {
    r.status = Status::error(ErrorCode::kBadArgument, "round: no UAV given");
    return r;
  }
  std::set<std::uint32_t> ids;
  for (const UavState& u : uavs) {
    const std::string who = "round: uav " + std::to_string(u.id);
    if (!isFinite(u.position_W) || !std::isfinite(u.yaw) || !std::isfinite(u.collision_radius) ||
        u.collision_radius < 0.0) {
      r.status = Status::error(ErrorCode::kBadArgument, who + ": pose or radius is not finite");
      return r;
    }
    if (!map_->bounds().contains(u.position_W)) {
      r.status = Status::error(ErrorCode::kBadArgument, who + ": position is outside the bounds");
      return r;
    }
    if (!ids.insert(u.id).second) {
      r.status = Status::error(ErrorCode::kBadArgument, who + ": duplicate id");
      return r;
    }
  }
  r.num_ises = ises.size();

  // 1. Viewpoints, 2. aggregation.
  auto t = Clock::now();
  ViewpointResult vr = cache_ ? cache_->viewpoints(*map_, ises, config_.viewpoints, parallel_for)
                              : generateViewpoints(*map_, ises, config_.viewpoints, parallel_for);
  if (!vr.status.ok()) {
    r.status = vr.status;
    return r;
  }
  r.unreachable_ises = std::move(vr.unreachable);
  r.ms.viewpoints = msSince(t);
  t = Clock::now();
  r.viewpoints = aggregateViewpoints(*map_, ises, vr.viewpoints, config_.viewpoints);
  r.ms.aggregation = msSince(t);

  // 3. Gain: C_q per viewpoint.
  t = Clock::now();
  {
    std::vector<Pose4> poses;
    poses.reserve(r.viewpoints.size());
    for (const Viewpoint& v : r.viewpoints) poses.push_back(v.pose);
    GainConfig gc;
    gc.camera = config_.viewpoints.camera;
    gc.fov_margin_deg = config_.gain_fov_margin_deg;
    r.visible = cache_ ? cache_->visible(*map_, ises, poses, gc, parallel_for)
                       : visibleIses(*map_, ises, poses, gc, parallel_for);
  }
  if (cache_) {
    const RoundCache::Stats& cs = cache_->stats();
    r.reuse = {cs.viewpoint_hits, cs.viewpoint_misses, cs.gain_hits, cs.gain_misses};
  }
  r.ms.gain = msSince(t);

  // 4. Roadmap: grow to the density target, densify near the new poses, insert the queries.
  t = Clock::now();
  Roadmap& rm = *roadmap_;
  rm.grow(config_.max_new_milestones_per_round);
  if (config_.densify_near_viewpoints) {
    std::vector<Eigen::Vector3d> points;
    for (const Viewpoint& v : r.viewpoints) points.push_back(v.pose.position_W);
    for (const UavState& u : uavs) points.push_back(u.position_W);
    rm.densify(points);
  }
  rm.clearQueries();
  for (const UavState& u : uavs) {
    QueryId q = 0;
    Roadmap::QueryOptions opt;
    // The camera never sees closer than its min range, so the ball around a UAV stays unknown
    // however long it looks around; it is free all the same (the UAV is in it).
    opt.exempt_radius = std::max(u.collision_radius + config_.viewpoints.camera.min_range, 1e-3);
    const Status s = rm.addQuery(u.position_W, &q, opt);
    if (!s.ok()) {
      r = RoundResult();
      r.status = Status::error(s.code, "round: uav " + std::to_string(u.id) + ": " + s.message);
      return r;
    }
    r.uav_query.push_back(q);
  }
  constexpr QueryId kNoQuery = std::numeric_limits<QueryId>::max();
  r.viewpoint_query.assign(r.viewpoints.size(), kNoQuery);
  for (std::size_t i = 0; i < r.viewpoints.size(); ++i) {
    QueryId q = 0;
    if (rm.addQuery(r.viewpoints[i].pose.position_W, &q).ok()) r.viewpoint_query[i] = q;
  }
  rm.compact();
  r.ms.roadmap = msSince(t);

  // 5. Distances: from each UAV to every pose; pose neighbourhoods within d_v_max.
  t = Clock::now();
  r.uav_distance.assign(uavs.size(), std::vector<double>(r.viewpoints.size(), kUnreachable));
  // Searches stop once every pose is settled: Dijkstra's distances to settled vertices are
  // final, and the roadmap beyond the last pose (most of the known free space) is not needed.
  std::vector<QueryId> pose_queries;
  for (QueryId q : r.viewpoint_query)
    if (q != kNoQuery) pose_queries.push_back(q);
  runParallel(parallel_for, uavs.size(), [&](std::size_t u) {
    const QueryId src[1] = {r.uav_query[u]};
    const SearchResult s =
        pose_queries.empty() ? SearchResult() : rm.searchTargets(src, pose_queries);
    for (std::size_t i = 0; i < r.viewpoints.size(); ++i) {
      if (r.viewpoint_query[i] != kNoQuery)
        r.uav_distance[u][i] = s.query_distance[r.viewpoint_query[i]];
    }
  });
  std::vector<std::uint32_t> reached;  // viewpoint indices some UAV can fly to
  for (std::uint32_t i = 0; i < r.viewpoints.size(); ++i) {
    bool ok = false;
    for (const auto& d : r.uav_distance) ok = ok || std::isfinite(d[i]);
    (ok ? reached : r.unreached_viewpoints).push_back(i);
  }
  {
    std::vector<bool> ise_reached(ises.size(), false);
    for (std::uint32_t i : reached)
      for (std::uint32_t k : r.viewpoints[i].source_ises) ise_reached[k] = true;
    for (const Viewpoint& v : r.viewpoints)
      for (std::uint32_t k : v.source_ises)
        if (!ise_reached[k]) r.unreached_ises.push_back(k);
    std::sort(r.unreached_ises.begin(), r.unreached_ises.end());
    r.unreached_ises.erase(std::unique(r.unreached_ises.begin(), r.unreached_ises.end()),
                           r.unreached_ises.end());
  }
  rm.compact();  // the UAV searches validated most of the reachable region
  std::vector<QueryId> reached_queries;
  for (std::uint32_t i : reached) reached_queries.push_back(r.viewpoint_query[i]);
  const PoseNeighbourhood hood =
      poseNeighbourhood(rm, reached_queries, config_.clustering.d_v_max, parallel_for);
  r.ms.distances = msSince(t);

  // 6. Clusters with gain.
  t = Clock::now();
  std::vector<double> priority;  // most informative poses seed clusters first
  for (std::uint32_t i : reached) priority.push_back(static_cast<double>(r.visible[i].size()));
  const ClusteringResult cr = clusterPoses(hood, config_.clustering, priority);
  r.grown_isolated = cr.grown;
  r.viewpoint_cluster.assign(r.viewpoints.size(), -1);
  r.clusters.resize(cr.clusters.size());
  for (std::size_t c = 0; c < cr.clusters.size(); ++c) {
    Cluster& cl = r.clusters[c];
    std::vector<const std::vector<std::uint32_t>*> sets;
    for (std::uint32_t k : cr.clusters[c]) {
      const std::uint32_t vp = reached[k];
      cl.viewpoints.push_back(vp);
      r.viewpoint_cluster[vp] = static_cast<int>(c);
      cl.covered.insert(cl.covered.end(), r.visible[vp].begin(), r.visible[vp].end());
    }
    std::sort(cl.covered.begin(), cl.covered.end());
    cl.covered.erase(std::unique(cl.covered.begin(), cl.covered.end()), cl.covered.end());
    cl.gain = clusterGain(cl.covered.size(), ises.size());
  }
  r.ms.clustering = msSince(t);

  // 7. Cluster links: one multi-source search per cluster gives the closest pose pair to every
  // other cluster and, bounded by the cluster's chain length, the intra-cluster matrix.
  t = Clock::now();
  if (config_.compute_cluster_links) {
    const std::size_t nc = r.clusters.size();
    r.cluster_links.assign(nc * nc, ClusterLink());
    // Every cluster's poses, grouped by cluster: a link search stops once it has reached each
    // cluster's nearest pose, which is all a link is (the farthest poses are not needed).
    std::vector<QueryId> clustered;
    std::vector<std::uint32_t> cluster_of;
    for (std::size_t c = 0; c < nc; ++c) {
      for (std::uint32_t vp : r.clusters[c].viewpoints) {
        clustered.push_back(r.viewpoint_query[vp]);
        cluster_of.push_back(static_cast<std::uint32_t>(c));
      }
    }
    runParallel(parallel_for, nc, [&](std::size_t c) {
      Cluster& cl = r.clusters[c];
      std::vector<QueryId> src;
      for (std::uint32_t vp : cl.viewpoints) src.push_back(r.viewpoint_query[vp]);
      const SearchResult s = rm.searchNearestOfGroups(src, clustered, cluster_of);
      for (std::size_t o = 0; o < nc; ++o) {
        ClusterLink& link = r.cluster_links[c * nc + o];
        for (std::uint32_t vp : r.clusters[o].viewpoints) {
          const double d = s.query_distance[r.viewpoint_query[vp]];
          if (d < link.distance) {
            link.distance = d;
            link.entry_viewpoint = vp;
            const QueryId from = s.query_origin[r.viewpoint_query[vp]];
            for (std::uint32_t e : cl.viewpoints)
              if (r.viewpoint_query[e] == from) link.exit_viewpoint = e;
          }
        }
      }
      const std::size_t m = cl.viewpoints.size();
      cl.member_distance.assign(m * m, kUnreachable);
      // Members are chained by hops below d_v_max, so (m - 1)·d_v_max bounds their distances.
      const double bound = static_cast<double>(m) * config_.clustering.d_v_max;
      for (std::size_t i = 0; i < m; ++i) {
        const QueryId one[1] = {src[i]};
        const SearchResult si = m == 1 ? SearchResult() : rm.searchTargets(one, src, bound);
        for (std::size_t j = 0; j < m; ++j) {
          cl.member_distance[i * m + j] = i == j ? 0.0 : si.query_distance[src[j]];
        }
      }
    });
    r.uav_cluster_links.assign(uavs.size(), std::vector<ClusterLink>(nc));
    for (std::size_t u = 0; u < uavs.size(); ++u) {
      for (std::size_t c = 0; c < nc; ++c) {
        ClusterLink& link = r.uav_cluster_links[u][c];
        for (std::uint32_t vp : r.clusters[c].viewpoints) {
          if (r.uav_distance[u][vp] < link.distance) {
            link.distance = r.uav_distance[u][vp];
            link.entry_viewpoint = vp;
          }
        }
      }
    }
  }
  r.ms.cluster_links = msSince(t);
  r.roadmap = rm.stats();
  r.ms.total = msSince(t_start);
  return r;
}

Status RoundPlanner::pathToViewpoint(const RoundResult& round, std::span<const UavState> uavs,
                                     std::size_t uav_index, std::uint32_t viewpoint,
                                     RoadmapPath* path) const {
  if (!round.status.ok()) return round.status;
  if (uav_index >= uavs.size() || uav_index >= round.uav_query.size() ||
      viewpoint >= round.viewpoint_query.size() ||
      round.viewpoint_query[viewpoint] == std::numeric_limits<QueryId>::max())
    return Status::error(ErrorCode::kBadArgument, "round: unknown UAV or viewpoint");
  std::vector<SphereObstacle> others;
  for (std::size_t k = 0; k < uavs.size(); ++k) {
    if (k == uav_index) continue;
    others.push_back(
        {uavs[k].position_W, uavs[k].collision_radius + uavs[uav_index].collision_radius});
  }
  return roadmap_->findPath(round.uav_query[uav_index], round.viewpoint_query[viewpoint], others,
                            path);
}

}  // namespace gs::planner
