#include "gs/planner/roadmap/roadmap.h"

#include "gs/mapping/ray_cast.h"
#include "roadmap/lazy_prm_star_graph.h"
#include "roadmap/roadmap_detail.h"
#include "roadmap/roadmap_impl.h"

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
