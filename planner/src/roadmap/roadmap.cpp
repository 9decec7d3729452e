#include "gs/planner/roadmap/roadmap.h"

#include "gs/mapping/ray_cast.h"
#include "roadmap/lazy_prm_star_graph.h"
#include "roadmap/roadmap_detail.h"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include <mutex>
#include <queue>
#include <random>
#include <unordered_map>
#include <unordered_set>

namespace gs::planner {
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

Roadmap::Roadmap(const PlannerMap* map, const Config& config)
    : map_(map), config_(config), impl_(std::make_unique<Impl>()) {
  const Aabb& b = config_.bounds;
  if (map_ == nullptr) {
    status_ = Status::error(ErrorCode::kBadArgument, "roadmap: map is null");
    return;
  }
  if (!b.min.allFinite() || !b.max.allFinite() || !((b.max - b.min).array() > 0.0).all()) {
    status_ =
        Status::error(ErrorCode::kBadArgument, "roadmap: bounds must be finite and non-empty");
    return;
  }
  if (!(config_.milestone_density > 0.0) || !(config_.query_milestone_radius > 0.0) ||
      !(config_.query_query_radius >= 0.0) || !(config_.densify_radius > 0.0) ||
      !(config_.invalidation_margin >= 0.0) || config_.query_milestone_neighbours < 1 ||
      config_.query_query_neighbours < 0) {
    status_ = Status::error(ErrorCode::kBadArgument,
                            "roadmap: radii, density and counts must be positive");
    return;
  }
  // OMPL's INFORM messages would flood the station's log on every setup.
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  auto space = std::make_shared<ompl::base::RealVectorStateSpace>(3);
  ompl::base::RealVectorBounds rb(3);
  for (int i = 0; i < 3; ++i) {
    rb.setLow(i, b.min[i]);
    rb.setHigh(i, b.max[i]);
  }
  space->setBounds(rb);
  impl_->map = map_;
  impl_->si = std::make_shared<ompl::base::SpaceInformation>(space);
  impl_->si->setStateValidityChecker(
      std::make_shared<detail::MapStateValidityChecker>(impl_->si, map_));
  impl_->si->setMotionValidator(std::make_shared<detail::MapMotionValidator>(impl_->si, map_));
  impl_->si->setup();
  impl_->prm = std::make_shared<detail::LazyPrmStarGraph>(impl_->si);
  impl_->prm->setProblemDefinition(std::make_shared<ompl::base::ProblemDefinition>(impl_->si));
  impl_->prm->setup();
  impl_->rng.seed(config_.seed);
}

Roadmap::~Roadmap() {
  if (impl_ && impl_->si) impl_->clearQueries();
}

std::size_t Roadmap::grow(std::size_t max_new) {
  if (!status_.ok()) return 0;
  impl_->clearQueries();
  const bool observed_only = config_.sample_observed_only;
  const Aabb region =
      observed_only ? samplingRegion(config_.bounds, map_->observedBounds(), config_.sample_margin,
                                     impl_->sampled_any ? &impl_->sampled : nullptr)
                    : config_.bounds;
  const Eigen::Vector3d extent = region.max - region.min;
  const double target_d = std::min(static_cast<double>(config_.max_milestones),
                                   config_.milestone_density * extent.prod());
  const auto target = static_cast<std::size_t>(target_d);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::size_t added = 0;
  // The old region already has its share: a grown region gets new milestones in its new part.
  const bool skip_old = observed_only && impl_->sampled_any;
  std::size_t attempts = 0;
  std::size_t& uniform = impl_->num_uniform;
  const std::size_t max_attempts = 64 * (target > uniform ? target - uniform : 0) + 1000;
  while (uniform < target && impl_->num_milestones < config_.max_milestones && added < max_new &&
         attempts < max_attempts) {
    ++attempts;
    Eigen::Vector3d p;
    for (int i = 0; i < 3; ++i) p[i] = region.min[i] + u01(impl_->rng) * extent[i];
    if (skip_old && impl_->sampled.contains(p)) continue;
    impl_->addMilestone(p);
    ++added;
    ++uniform;
  }
  if (observed_only && uniform >= target) {
    impl_->sampled = region;
    impl_->sampled_any = true;
  }
  return added;
}

std::size_t Roadmap::densify(std::span<const Eigen::Vector3d> points_W) {
  if (!status_.ok()) return 0;
  impl_->clearQueries();
  std::uniform_real_distribution<double> u11(-1.0, 1.0);
  std::size_t added = 0;
  const double r = config_.densify_radius;
  for (const Eigen::Vector3d& p : points_W) {
    if (!isFinite(p) || !config_.bounds.contains(p)) continue;
    if (impl_->num_milestones >= config_.max_milestones) break;
    int free = 0;
    forEachInRadius(impl_->milestone_grid, p, r, kGridCell, [&](std::uint32_t id) {
      if ((impl_->position[id] - p).norm() <= r && impl_->vertexValid(id)) ++free;
    });
    for (int k = 0; k < config_.densify_samples && free < config_.min_free_neighbours; ++k) {
      Eigen::Vector3d q;
      do {
        q = Eigen::Vector3d(u11(impl_->rng), u11(impl_->rng), u11(impl_->rng));
      } while (q.squaredNorm() > 1.0);
      q = p + r * q;
      // Only free samples are worth a milestone here: the point is to connect a sparse spot.
      if (!config_.bounds.contains(q) || !map_->isPoseFree(q)) continue;
      impl_->addMilestone(q);
      ++added;
      ++free;
    }
  }
  return added;
}

void Roadmap::invalidate(std::span<const mapping::BlockIndex> changed_blocks, double block_size) {
  if (!status_.ok() || !(block_size > 0.0)) return;
  const double cell = block_size;
  const double m = config_.invalidation_margin;
  std::unordered_set<mapping::Index3, mapping::Index3Hash> dirty;
  for (const mapping::BlockIndex& b : changed_blocks) {
    const Eigen::Vector3d lo = b.cast<double>() * block_size - Eigen::Vector3d::Constant(m);
    const Eigen::Vector3d hi =
        (b.cast<double>() + Eigen::Vector3d::Ones()) * block_size + Eigen::Vector3d::Constant(m);
    const mapping::Index3 clo = cellOf(lo, cell);
    const mapping::Index3 chi = cellOf(hi, cell);
    for (int z = clo.z(); z <= chi.z(); ++z)
      for (int y = clo.y(); y <= chi.y(); ++y)
        for (int x = clo.x(); x <= chi.x(); ++x) dirty.insert(mapping::Index3(x, y, z));
  }
  if (dirty.empty()) return;
  for (std::size_t v = 0; v < impl_->vertex_validity.size(); ++v) {
    if (dirty.count(cellOf(impl_->position[v], cell))) impl_->vertex_validity[v].store(kUnknown);
  }
  std::size_t reset = 0;
  auto touch = [&](const Edge& e, std::atomic<std::uint8_t>& flag) {
    if (flag.load() == kUnknown) return;
    bool hit = false;
    mapping::traverseGrid(impl_->position[e.a], impl_->position[e.b], cell,
                          [&](const mapping::Index3& c, double, double) {
                            hit = dirty.count(c) != 0;
                            return !hit;
                          });
    if (hit) {
      flag.store(kUnknown);
      ++reset;
    }
  };
  for (std::size_t i = 0; i < impl_->edges.size(); ++i)
    touch(impl_->edges[i], impl_->edge_validity[i]);
  for (std::size_t i = 0; i < impl_->query_edges.size(); ++i)
    touch(impl_->query_edges[i], impl_->query_edge_validity[i]);
  impl_->last_invalidated = reset;
  impl_->compact_fresh = false;
}

void Roadmap::invalidateAll() {
  impl_->vertex_validity.fill(kUnknown);
  impl_->edge_validity.fill(kUnknown);
  impl_->query_edge_validity.fill(kUnknown);
  impl_->last_invalidated = impl_->edges.size() + impl_->query_edges.size();
  impl_->compact_fresh = false;
}

void Roadmap::clearQueries() {
  if (status_.ok()) impl_->clearQueries();
}

Status Roadmap::addQuery(const Eigen::Vector3d& p_W, QueryId* id, const QueryOptions& options) {
  if (!status_.ok()) return status_;
  if (!isFinite(p_W))
    return Status::error(ErrorCode::kBadArgument, "roadmap: query point is not finite");
  if (!config_.bounds.contains(p_W))
    return Status::error(ErrorCode::kBadArgument, "roadmap: query point is outside the bounds");
  if (!(options.exempt_radius >= 0.0) || !std::isfinite(options.exempt_radius))
    return Status::error(ErrorCode::kBadArgument, "roadmap: exempt radius must be finite, >= 0");
  if (options.exempt_radius == 0.0 && !map_->isPoseFree(p_W))
    return Status::error(ErrorCode::kBadPose, "roadmap: query point is not in free space");
  Impl& m = *impl_;
  if (m.query_adjacency.size() < m.num_milestones) m.query_adjacency.resize(m.num_milestones);
  ompl::base::State* s = m.si->allocState();
  auto* rs = s->as<ompl::base::RealVectorStateSpace::StateType>();
  for (int i = 0; i < 3; ++i) rs->values[i] = p_W[i];
  m.query_states.push_back(s);
  const auto v = static_cast<std::uint32_t>(m.position.size());
  m.position.push_back(p_W);
  m.state.push_back(s);
  m.exempt_radius.push_back(options.exempt_radius);
  m.vertex_validity.emplace_back(kValid);
  m.query_adjacency.emplace_back();

  std::vector<std::pair<double, std::uint32_t>> near;
  forEachInRadius(m.milestone_grid, p_W, config_.query_milestone_radius, kGridCell,
                  [&](std::uint32_t id) {
                    const double d = (m.position[id] - p_W).norm();
                    if (d <= config_.query_milestone_radius) near.emplace_back(d, id);
                  });
  std::sort(near.begin(), near.end());
  int connected = 0;
  for (const auto& [d, id] : near) {
    if (connected >= config_.query_milestone_neighbours) break;
    if (!m.vertexValid(id)) continue;
    m.addQueryEdge(v, id);
    ++connected;
  }
  const double rq = config_.query_query_radius;
  near.clear();
  forEachInRadius(m.query_grid, p_W, rq, std::max(rq, 0.5), [&](std::uint32_t other) {
    const double d = (m.position[other] - p_W).norm();
    if (d <= rq) near.emplace_back(d, other);
  });
  std::sort(near.begin(), near.end());
  // Earlier queries already chose their neighbours; a later one adds its nearest few, so every
  // query keeps short direct links without the overlay growing quadratically in dense spots.
  for (std::size_t k = 0; k < near.size() && static_cast<int>(k) < config_.query_query_neighbours;
       ++k)
    m.addQueryEdge(v, near[k].second);
  m.query_grid[cellOf(p_W, std::max(rq, 0.5))].push_back(v);
  *id = static_cast<QueryId>(v - m.num_milestones);
  return Status::success();
}

void Roadmap::compact() {
  if (status_.ok()) impl_->buildCompact();
}

std::size_t Roadmap::numQueries() const { return impl_->position.size() - impl_->num_milestones; }

Eigen::Vector3d Roadmap::queryPosition(QueryId id) const {
  return impl_->position[impl_->num_milestones + id];
}

SearchResult Roadmap::search(std::span<const QueryId> sources, double max_distance) const {
  return searchTargets(sources, {}, max_distance);
}

SearchResult Roadmap::searchTargets(std::span<const QueryId> sources,
                                    std::span<const QueryId> targets, double max_distance) const {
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
  const bool stop_on_targets = targets_left > 0;
  while (!heap.empty()) {
    const double d = heap.top().first;
    const std::uint32_t v = heap.top().second;
    heap.pop();
    if (d > dist[v]) continue;
    if (d > max_distance) break;
    if (v >= m.num_milestones) {
      const std::size_t q = v - m.num_milestones;
      result.query_distance[q] = d;
      result.query_origin[q] = origin[v];
      if (stop_on_targets && is_target[q] && --targets_left == 0) break;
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

RoadmapStats Roadmap::stats() const {
  RoadmapStats s;
  const Impl& m = *impl_;
  s.milestones = m.num_milestones;
  s.edges = m.edges.size();
  s.queries = numQueries();
  s.query_edges = m.query_edges.size();
  s.validated_vertices = m.vertex_validity.size() - m.vertex_validity.count(kUnknown);
  s.validated_edges = m.edge_validity.size() - m.edge_validity.count(kUnknown) +
                      m.query_edge_validity.size() - m.query_edge_validity.count(kUnknown);
  s.invalidated_edges = m.last_invalidated;
  return s;
}

}  // namespace gs::planner
