#include "gs/planner/mission_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "gs/planner/allocation/nnb_allocator.h"
#include "gs/planner/allocation/replan_policy.h"
#include "gs/planner/allocation/tsga_allocator.h"
#include "gs/planner/exploration/frontiers.h"
#include "gs/planner/round.h"
#include "gs/planner/tsp/atsp.h"
#include "intra_paths.h"
#include "keep_out.h"

namespace gs::planner {
namespace {

using Clock = std::chrono::steady_clock;
// Dead ends after which an ISE is given up: more than one, since a map update can open a path.
constexpr int kMaxDeadEnds = 3;
// Voxels around an ISE whose unknown part gives its frontier direction (frontier_shift).
constexpr int kFrontierRadius = 2;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

RoundConfig roundConfig(const MissionPlannerConfig& c) {
  RoundConfig r;
  r.viewpoints = c.viewpoints;
  r.clustering = c.clustering;
  r.roadmap.bounds = c.map_view.bounds;
  r.roadmap.seed = c.seed;
  r.reuse_between_rounds = c.reuse_between_rounds;
  return r;
}

}  // namespace

struct MissionPlanner::State {
  std::unique_ptr<LayerMapView> view;
  const mapping::Mapper* mapper = nullptr;
  std::unique_ptr<RoundPlanner> round;
  std::vector<mapping::BlockIndex> pending_changes;
  std::unordered_map<mapping::GlobalVoxelIndex, int, mapping::Index3Hash> visits;
  std::unordered_set<mapping::Index3, mapping::Index3Hash> swept;  // recovery sweeps done
  std::unordered_map<uint32_t, int> relocations;           // per UAV, since it last had a cluster
  std::unordered_map<uint32_t, int> unposed_explorations;  // the same, for ISEs without poses
  std::unordered_set<mapping::Index3, mapping::Index3Hash> explored;  // frontier cells flown to
  // Per ISE: plans in which a pose seeing it was skipped for having no path from the pose before.
  std::unordered_map<mapping::GlobalVoxelIndex, int, mapping::Index3Hash> dead_ends;
  // Per ISE: plans seeing it that the station could not send (planRefused).
  std::unordered_map<mapping::GlobalVoxelIndex, int, mapping::Index3Hash> refusals;
  uint64_t rounds = 0;
};

MissionPlanner::MissionPlanner(const MissionPlannerConfig& config, ParallelFor parallel_for)
    : config_(config),
      status_(validate(config)),
      parallel_for_(std::move(parallel_for)),
      state_(std::make_unique<State>()) {}

MissionPlanner::~MissionPlanner() = default;

namespace {

template <class Map>
std::vector<std::pair<mapping::GlobalVoxelIndex, int>> sortedCounts(const Map& m) {
  std::vector<std::pair<mapping::GlobalVoxelIndex, int>> out(m.begin(), m.end());
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return mapping::Index3Less()(a.first, b.first); });
  return out;
}

template <class Set>
std::vector<mapping::Index3> sortedSet(const Set& s) {
  std::vector<mapping::Index3> out(s.begin(), s.end());
  std::sort(out.begin(), out.end(), mapping::Index3Less());
  return out;
}

}  // namespace

PlannerMemory MissionPlanner::memory() const {
  const State& st = *state_;
  return {sortedCounts(st.visits), sortedCounts(st.dead_ends), sortedCounts(st.refusals),
          sortedSet(st.explored), sortedSet(st.swept)};
}

void MissionPlanner::restoreMemory(const PlannerMemory& memory) {
  State& st = *state_;
  st.visits = {memory.visits.begin(), memory.visits.end()};
  st.dead_ends = {memory.dead_ends.begin(), memory.dead_ends.end()};
  st.refusals = {memory.refusals.begin(), memory.refusals.end()};
  st.explored = {memory.explored.begin(), memory.explored.end()};
  st.swept = {memory.swept.begin(), memory.swept.end()};
}

void MissionPlanner::planRefused(const std::vector<mapping::GlobalVoxelIndex>& scheduled) {
  for (const auto& v : scheduled) ++state_->refusals[v];
}

void MissionPlanner::mapChanged(std::span<const mapping::BlockIndex> blocks) {
  state_->pending_changes.insert(state_->pending_changes.end(), blocks.begin(), blocks.end());
}

bool MissionPlanner::shouldReplan(const std::vector<mapping::GlobalVoxelIndex>& scheduled,
                                  const mapping::IseTracker& ises) const {
  if (scheduled.empty()) return false;
  allocation::PlanProgress progress;
  progress.scheduled_ises = static_cast<int>(scheduled.size());
  for (const auto& v : scheduled) progress.completed_ises += ises.contains(v) ? 0 : 1;
  const allocation::ReplanPolicy policy(config_.replan);
  return policy.decide(progress) == allocation::ReplanAction::kReplan;
}

FleetPlan MissionPlanner::plan(const mapping::Mapper& map,
                               const std::vector<UavPlanningInput>& uavs,
                               std::span<const KeepOut> keep_out) {
  FleetPlan out;
  if (!status_.ok()) {
    out.status = status_;
    return out;
  }
  try {
    for (const auto& k : keep_out) {
      if (!isFinite(k.center_W) || !std::isfinite(k.radius) || k.radius < 0.0) {
        out.status = Status::error(ErrorCode::kBadArgument,
                                   "planner: keep_out of uav " + std::to_string(k.uav_id) +
                                       " is not finite or has a negative radius");
        return out;
      }
    }
    return planRound(map, uavs, keep_out);
  } catch (const std::exception& e) {
    // The allocation and TSP libraries check their preconditions by throwing; a round that
    // breaks one is a failed round, not a station that stops.
    out.status = Status::error(ErrorCode::kBadArgument, std::string("planner: ") + e.what());
    return out;
  }
}

FleetPlan MissionPlanner::planRound(const mapping::Mapper& map,
                                    const std::vector<UavPlanningInput>& uavs,
                                    std::span<const KeepOut> keep_out) {
  const auto t_start = Clock::now();
  FleetPlan out;
  State& st = *state_;
  const auto& layer = map.layer();

  // The map view and the roadmap live as long as the mapper they read.
  if (st.mapper != &map || !st.round) {
    st.view = std::make_unique<LayerMapView>(&layer, &map.collision(), config_.map_view,
                                             map.surfaceCollision(),
                                             map.config().hit_obstacles ? &map.hits() : nullptr);
    st.round = std::make_unique<RoundPlanner>(st.view.get(), roundConfig(config_));
    st.mapper = &map;
    st.pending_changes.clear();
  } else if (!st.pending_changes.empty()) {
    std::sort(st.pending_changes.begin(), st.pending_changes.end(), mapping::Index3Less());
    st.pending_changes.erase(std::unique(st.pending_changes.begin(), st.pending_changes.end()),
                             st.pending_changes.end());
    st.round->mapChanged(st.pending_changes, layer.blockSize());
    st.pending_changes.clear();
  }
  if (!st.round->status().ok()) {
    out.status = st.round->status();
    return out;
  }

  // ISEs the UAVs keeping their plans will see are theirs: leave them out of this round so an
  // idle UAV gets only clusters no other UAV holds (paper, end of IV-C).
  std::unordered_set<mapping::GlobalVoxelIndex, mapping::Index3Hash> held;
  for (const auto& u : uavs) {
    if (u.needs_plan) continue;
    for (const auto& v : u.scheduled_ises) {
      if (map.ises().contains(v)) held.insert(v);
    }
  }
  // A UAV that finished its plan has visited its scheduled ISEs; count the ones still open.
  for (const auto& u : uavs) {
    if (!u.needs_plan || !u.finished_plan) continue;
    for (const auto& v : u.scheduled_ises) {
      if (map.ises().contains(v)) ++st.visits[v];
    }
  }
  std::vector<mapping::GlobalVoxelIndex> free_ises;
  for (const auto& v : map.ises().ises()) {
    if (held.count(v)) continue;
    const auto it = st.visits.find(v);
    const auto dead = st.dead_ends.find(v);
    const auto refused = st.refusals.find(v);
    if ((it != st.visits.end() && it->second >= config_.max_visits_per_ise) ||
        (dead != st.dead_ends.end() && dead->second >= kMaxDeadEnds) ||
        (refused != st.refusals.end() && refused->second >= kMaxRefusals)) {
      ++out.ises_given_up;
      continue;
    }
    free_ises.push_back(v);
  }
  out.ises = free_ises.size() + held.size() + out.ises_given_up;
  out.ises_held = held.size();
  const std::vector<IseInput> ise_inputs = makeIseInputs(
      layer, free_ises, config_.viewpoints.frontier_shift > 0.0 ? kFrontierRadius : 0);

  std::vector<UavState> round_uavs;
  for (const auto& u : uavs) {
    round_uavs.push_back({u.id, u.pose.position_W, u.pose.yaw, config_.map_view.collision_radius});
  }
  const RoundResult round = st.round->run(ise_inputs, round_uavs, parallel_for_);
  ++st.rounds;
  if (!round.status.ok()) {
    out.status = round.status;
    out.ms_total = msSince(t_start);
    return out;
  }
  out.ises_no_pose = round.unreachable_ises.size();
  out.ises_unreached = round.unreached_ises.size();
  out.ises_unreachable = out.ises_no_pose + out.ises_unreached + out.ises_given_up;
  out.ms_by_stage = {{"viewpoints", round.ms.viewpoints},
                     {"aggregation", round.ms.aggregation},
                     {"gain", round.ms.gain},
                     {"roadmap", round.ms.roadmap},
                     {"distances", round.ms.distances},
                     {"clustering", round.ms.clustering},
                     {"cluster_links", round.ms.cluster_links}};

  const int M = static_cast<int>(round.clusters.size());
  for (size_t i = 0; i < round.viewpoints.size(); ++i) {
    out.viewpoints.push_back({round.viewpoints[i].pose, round.viewpoint_cluster[i],
                              static_cast<int>(round.visible[i].size())});
  }
  for (int c = 0; c < M; ++c) {
    ClusterInfo ci;
    ci.id = c;
    ci.gain = round.clusters[c].gain;
    ci.viewpoints.assign(round.clusters[c].viewpoints.begin(), round.clusters[c].viewpoints.end());
    out.clusters.push_back(std::move(ci));
  }
  // Complete only when no ISE outside C_rem has a valid pose; poses the UAVs cannot reach yet
  // are not the end (a look around reveals the free space the roadmap needs).
  out.nothing_left = round.viewpoints.empty();

  // Who is planned this round, as indices into the round's UAV list.
  std::vector<int> planned;
  for (size_t k = 0; k < uavs.size(); ++k) {
    if (uavs[k].needs_plan) planned.push_back(static_cast<int>(k));
  }
  for (int k : planned) out.paths.push_back(UavPath{uavs[k].id, {}, {}, {}, 0.0, 0.0});
  // Nothing reachable from here: look around once at this spot (new frames reveal the free
  // space the roadmap needs) instead of idling. Already looked around here (valid poses exist,
  // but the free space known around the UAV reaches none of them): move a few metres through
  // known free space — up first, since a horizontal camera maps little above and below itself
  // — and look around there. A bounded number of such moves per UAV between plans with
  // clusters, so a mission whose poses are truly unreachable still ends.
  auto spotOf = [](const Eigen::Vector3d& p) {
    return mapping::Index3(static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y())),
                           static_cast<int>(std::floor(p.z())));
  };
  auto sweepIfStuck = [&](int k, UavPath& path) {
    if (!path.clusters.empty()) {
      st.relocations[uavs[k].id] = 0;
      st.unposed_explorations[uavs[k].id] = 0;
    }
    if (!path.waypoints.empty() || out.nothing_left) return;
    Eigen::Vector3d p = uavs[k].pose.position_W;
    if (!st.swept.insert(spotOf(p)).second) {
      int& moves = st.relocations[uavs[k].id];
      if (moves >= config_.max_relocations) return;
      // The blind ball around the UAV (never in front of its camera) is exempt from the check,
      // as it is for the roadmap's UAV queries.
      const double blind = config_.map_view.collision_radius + config_.viewpoints.camera.min_range;
      bool moved = false;
      for (double frac : {1.0, 0.5, 0.25}) {
        const double step = blind + frac * config_.relocation_step;
        for (int d = 0; d < 10 && !moved; ++d) {
          const double a = (d - 1) * 0.7853981633974483;  // 0: up; 1..8: compass; 9: down
          const Eigen::Vector3d dir = d == 0   ? Eigen::Vector3d::UnitZ()
                                      : d == 9 ? -Eigen::Vector3d::UnitZ()
                                               : Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
          const Eigen::Vector3d to = p + step * dir;
          const Eigen::Vector3d from = p + std::min(step, blind + 0.5) * dir;
          if (st.swept.count(spotOf(to)) || !isSegmentFree(*st.view, from, to)) continue;
          // The blind part keeps clear of surface already seen (no nearer than the UAV is).
          const double need =
              std::min(config_.map_view.collision_radius,
                       st.view->seenSurfaceDistance(p, config_.map_view.collision_radius)) -
              1e-6;
          bool near_clear = true;
          const double res = st.view->motionResolution();
          for (double s = 0.0; s < (from - p).norm() && near_clear; s += res) {
            near_clear = st.view->isClearOfSeenSurface(p + s * dir, need);
          }
          if (!near_clear) continue;
          path.waypoints.push_back({to, uavs[k].pose.yaw, false});
          path.length_m += step;
          st.swept.insert(spotOf(to));
          p = to;
          moved = true;
        }
        if (moved) break;
      }
      if (!moved) return;
      ++moves;
    }
    for (int i = 1; i <= 4; ++i) {
      path.waypoints.push_back({p, wrapAngle(uavs[k].pose.yaw + i * 1.5707963267948966), true});
    }
    path.recovery_sweep = true;
  };
  // Others' spheres block only the first leg, and not where a UAV already is inside one.
  auto firstLegObstacles = [&](int k, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
    std::vector<SphereObstacle> obstacles;
    for (size_t j = 0; j < uavs.size(); ++j) {
      if (static_cast<int>(j) == k) continue;
      const SphereObstacle o{uavs[j].pose.position_W, 2.0 * config_.map_view.collision_radius};
      if ((o.center_W - from).norm() > o.radius && (o.center_W - to).norm() > o.radius) {
        obstacles.push_back(o);
      }
    }
    return obstacles;
  };
  // Frontier exploration (exploration/frontiers.h): a UAV takes the nearest (roadmap length)
  // frontier cell not flown to before nor taken this round, flies there and looks around.
  // Targets are computed once per round, on first use; `near_unreachable` keeps only cells
  // within camera range (plus the pose clearance) of an ISE with no pose in known free space.
  const double clearance = config_.map_view.unknown_clearance >= 0.0
                               ? config_.map_view.unknown_clearance
                               : config_.map_view.collision_radius;
  std::vector<FrontierTarget> targets;
  std::vector<QueryId> target_query;
  std::vector<size_t> target_of;
  std::vector<char> taken;
  bool targets_ready = false;
  auto prepareTargets = [&](bool near_unreachable) {
    if (targets_ready) return;
    targets_ready = true;
    FrontierConfig fc;
    fc.cell_size = config_.frontier_cell;
    targets = frontierTargets(layer, *st.view, clearance, fc);
    std::vector<Eigen::Vector3d> unreachable_W;
    for (uint32_t i : round.unreachable_ises) {
      unreachable_W.push_back(layer.voxelCenter(ise_inputs[i].voxel));
    }
    const double near = config_.viewpoints.camera.max_range + clearance;
    auto nearUnreachable = [&](const Eigen::Vector3d& p_W) {
      for (const auto& v : unreachable_W) {
        if ((v - p_W).norm() <= near) return true;
      }
      return false;
    };
    for (size_t i = 0; i < targets.size(); ++i) {
      QueryId q = 0;
      if (st.explored.count(targets[i].cell)) continue;
      if (near_unreachable && !nearUnreachable(targets[i].pose.position_W)) continue;
      if (!st.round->addQuery(targets[i].pose.position_W, &q).ok()) continue;
      target_query.push_back(q);
      target_of.push_back(i);
    }
    taken.assign(target_query.size(), 0);
    out.frontiers = target_query.size();
  };
  auto exploreFrontier = [&](int k, UavPath& path) {
    if (target_query.empty()) return false;
    const QueryId src[1] = {round.uav_query[k]};
    const SearchResult s = st.round->roadmap().searchTargets(src, target_query);
    int best = -1;
    for (size_t t = 0; t < target_query.size(); ++t) {
      const double d = s.query_distance[target_query[t]];
      if (taken[t] || !std::isfinite(d)) continue;
      if (best < 0 || d < s.query_distance[target_query[best]]) best = static_cast<int>(t);
    }
    if (best < 0) return false;
    const FrontierTarget& target = targets[target_of[best]];
    RoadmapPath leg;
    const auto obstacles = firstLegObstacles(
        k, st.round->roadmap().queryPosition(round.uav_query[k]), target.pose.position_W);
    if (!st.round->roadmap().findPath(round.uav_query[k], target_query[best], obstacles, &leg).ok())
      return false;  // another UAV in the way now: a later round
    taken[best] = 1;
    st.explored.insert(target.cell);
    path.waypoints.clear();
    for (size_t w = 1; w + 1 < leg.waypoints_W.size(); ++w) {
      path.waypoints.push_back({leg.waypoints_W[w], target.pose.yaw, false});
    }
    for (int i = 0; i < 4; ++i) {
      path.waypoints.push_back(
          {target.pose.position_W, wrapAngle(target.pose.yaw + i * 1.5707963267948966), true});
    }
    path.length_m = leg.length;
    path.exploring = true;
    out.nothing_left = false;
    return true;
  };
  // Surface seen, but no ISE left has a pose in the free space known so far (a lone UAV that
  // mapped a little from a start high on the structure): each asking UAV explores the
  // frontiers near those ISEs, a bounded number of times between plans with clusters, before
  // the mission is complete. Only then: a UAV given nothing while other ISEs have poses
  // it cannot reach yet sweeps and relocates instead (exploring there too was tried: S1 with
  // 3 UAVs took 6.6 % longer for 0.3 % more coverage, and the lone S2 UAV was not helped).
  const bool only_unposed_left = out.nothing_left && !round.unreachable_ises.empty();
  auto stuck = [&](int k, UavPath& path) {
    if (path.waypoints.empty() && only_unposed_left && config_.max_unposed_explorations > 0) {
      int& n = st.unposed_explorations[uavs[k].id];
      if (n < config_.max_unposed_explorations) {
        prepareTargets(/*near_unreachable=*/true);
        if (exploreFrontier(k, path)) {
          ++n;
          return;
        }
      }
    }
    sweepIfStuck(k, path);
  };
  // No surface seen yet: nothing for the ISE pipeline to plan, so every asking UAV, in input
  // order, explores the bounds.
  if (out.nothing_left && config_.explore_without_surface && !planned.empty() &&
      !surfaceSeen(layer, map.config().hit_obstacles ? &map.hits() : nullptr)) {
    prepareTargets(/*near_unreachable=*/false);
    for (size_t a = 0; a < planned.size(); ++a) exploreFrontier(planned[a], out.paths[a]);
  }
  if (M == 0 || planned.empty()) {
    for (size_t a = 0; a < planned.size(); ++a) {
      if (out.paths[a].waypoints.empty()) stuck(planned[a], out.paths[a]);
    }
    out.ms_total = msSince(t_start);
    return out;
  }

  // Cluster graph (eq. 2-3): inter lengths from clusters and UAV starts, intra lengths from
  // the entry pose each predecessor leads to.
  const auto t_graph = Clock::now();
  auto memberIndex = [&](int c, uint32_t viewpoint) {
    const auto& vps = round.clusters[c].viewpoints;
    return static_cast<int>(std::lower_bound(vps.begin(), vps.end(), viewpoint) - vps.begin());
  };
  const int N = static_cast<int>(uavs.size());
  auto entryOf = [&](int from_node, int to) -> const ClusterLink& {
    return from_node < M ? round.link(from_node, to) : round.uav_cluster_links[from_node - M][to];
  };
  std::vector<IntraPaths> intra;
  intra.reserve(M);
  for (int c = 0; c < M; ++c)
    intra.emplace_back(&round.clusters[c], &round.visible, config_.seed + c,
                       config_.min_member_ises);
  auto graph = allocation::ClusterGraph::sized(M, N);
  graph.lambda_tc = config_.lambda_tc;
  graph.lambda_ic = config_.lambda_ic;
  for (int c = 0; c < M; ++c) graph.gain[c] = round.clusters[c].gain;
  for (int from = 0; from < M + N; ++from) {
    for (int to = 0; to < M; ++to) {
      if (from == to) {
        graph.inter(from, to) = kUnreachable;
        graph.intra(from, to) = kUnreachable;
        continue;
      }
      const ClusterLink& link = entryOf(from, to);
      graph.inter(from, to) = link.distance;
      graph.intra(from, to) = std::isfinite(link.distance)
                                  ? intra[to].length(memberIndex(to, link.entry_viewpoint))
                                  : kUnreachable;
    }
  }
  out.ms_by_stage.push_back({"intra_paths", msSince(t_graph)});
  const auto t_alloc = Clock::now();
  std::unique_ptr<allocation::Allocator> allocator;
  if (config_.algorithm == "nnb") {
    allocator = std::make_unique<allocation::NnbAllocator>();
  } else {
    allocation::TsgaConfig tc;
    tc.seed = config_.seed + st.rounds;
    tc.parallel_for = parallel_for_;
    allocator = std::make_unique<allocation::TsgaAllocator>(tc);
  }
  // UAV k's start node is uavNode(k); the UAVs keeping their plans weigh in on the allocation
  // (TSGA; NNB, the baseline, plans each asking UAV's nearest cluster alone).
  allocation::Allocation alloc = allocation::allocateFor(
      *allocator, graph, planned, config_.fleet_allocation && config_.algorithm != "nnb");
  out.ms_by_stage.push_back({"allocation", msSince(t_alloc)});
  // The allocation decides which clusters are whose; with "best" a UAV then flies the best of
  // its own first rather than a stepping stone into it (see leadWithBestUtility).
  if (config_.first_cluster == "best") allocation::leadWithBestUtility(graph, alloc);

  // Expand each UAV's cluster order into waypoints: roadmap paths between consecutive poses,
  // shortcut and checked against the other UAVs' current positions.
  const auto t_paths = Clock::now();
  for (size_t a = 0; a < alloc.assignments.size(); ++a) {
    const int k = alloc.assignments[a].uav;
    UavPath& path = out.paths[a];
    path.utility = alloc.assignments[a].utility;
    path.allocated_clusters = static_cast<int>(alloc.assignments[a].clusters.size());
    for (int c = 0; c < M; ++c) {
      path.reachable_clusters += std::isfinite(round.uav_cluster_links[k][c].distance) ? 1 : 0;
    }
    QueryId at = round.uav_query[k];
    int prev_node = M + k;
    std::set<uint32_t> seen_ises;
    const KeepOutSpheres keep = keepOutSpheresFor(keep_out, uavs[k].id, uavs[k].pose.position_W);
    for (int c : alloc.assignments[a].clusters) {
      if (config_.horizon_clusters > 0 &&
          static_cast<int>(path.clusters.size()) >= config_.horizon_clusters) {
        break;
      }
      const ClusterLink& link = entryOf(prev_node, c);
      const std::vector<int>& order = intra[c].order(memberIndex(c, link.entry_viewpoint));
      int members_reached = 0;
      bool blocked_by_uav = false;
      for (int member : order) {
        const uint32_t vp = round.clusters[c].viewpoints[member];
        RoadmapPath leg;
        // Other UAVs are where they are now only for the first leg; by the later legs they
        // have moved on. A UAV already inside another's sphere (e.g. neighbours at the start)
        // cannot avoid it by planning, so such spheres are left out rather than blocking it.
        std::vector<SphereObstacle> leg_obstacles;
        if (path.waypoints.empty()) {
          leg_obstacles = firstLegObstacles(k, st.round->roadmap().queryPosition(at),
                                            round.viewpoints[vp].pose.position_W);
        }
        // A pose where another UAV will stay: left for a later round, or, beside a lost UAV,
        // a dead end (given up in the end: it will not move away).
        const int inside = keep.containing(round.viewpoints[vp].pose.position_W);
        if (inside >= 0) {
          if (keep.lasting[inside]) {
            for (uint32_t i : round.visible[vp]) ++st.dead_ends[ise_inputs[i].voxel];
          }
          continue;
        }
        Status found =
            st.round->roadmap().findPath(at, round.viewpoint_query[vp], leg_obstacles, &leg);
        // A leg through a keep-out is searched again around every keep-out.
        const int crossed = found.ok() ? keep.crossedBy(leg.waypoints_W) : -1;
        if (crossed >= 0) {
          std::vector<SphereObstacle> around = leg_obstacles;
          around.insert(around.end(), keep.spheres.begin(), keep.spheres.end());
          found = st.round->roadmap().findPath(at, round.viewpoint_query[vp], around, &leg);
          if (!found.ok() && !keep.lasting[crossed]) {
            blocked_by_uav = true;  // around a UAV that will move on: a later round
            break;
          }
        }
        if (!found.ok()) {
          if (!leg_obstacles.empty()) {
            blocked_by_uav = true;  // another UAV in the way now: leave it for a later round
            break;
          }
          // Members are chained by hops of at most d_v_max, and their distances are searched
          // only up to the chain's length, so one may have no path from here. Skip it; a later
          // round can enter the cluster there. Its ISEs count a dead end, so a pose that no path
          // ever reaches is given up rather than allocated (and skipped) forever.
          for (uint32_t i : round.visible[vp]) ++st.dead_ends[ise_inputs[i].voxel];
          continue;
        }
        ++members_reached;
        const Pose4& pose = round.viewpoints[vp].pose;
        for (size_t w = 1; w + 1 < leg.waypoints_W.size(); ++w) {
          path.waypoints.push_back({leg.waypoints_W[w], pose.yaw, false});
        }
        path.waypoints.push_back({pose.position_W, pose.yaw, true});
        path.length_m += leg.length;
        at = round.viewpoint_query[vp];
        for (uint32_t i : round.visible[vp]) seen_ises.insert(i);
      }
      if (blocked_by_uav || members_reached == 0) {
        path.blocked = true;
        break;
      }
      path.clusters.push_back(c);
      out.clusters[c].uav = static_cast<int>(uavs[k].id);
      prev_node = c;
    }
    for (uint32_t i : seen_ises) path.scheduled_ises.push_back(ise_inputs[i].voxel);
    stuck(k, path);
  }
  out.ms_by_stage.push_back({"paths", msSince(t_paths)});
  out.ms_total = msSince(t_start);
  return out;
}

}  // namespace gs::planner
