#include "roadmap/lazy_prm_star_graph.h"

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <algorithm>
#include <cmath>

namespace gs::planner::detail {

Eigen::Vector3d toEigen(const ompl::base::State* state) {
  const auto* s = state->as<ompl::base::RealVectorStateSpace::StateType>();
  return {s->values[0], s->values[1], s->values[2]};
}

bool MapStateValidityChecker::isValid(const ompl::base::State* state) const {
  return map_->isPoseFree(toEigen(state));
}

bool MapMotionValidator::checkMotion(const ompl::base::State* s1,
                                     const ompl::base::State* s2) const {
  return isSegmentFree(*map_, toEigen(s1), toEigen(s2));
}

bool MapMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                                     std::pair<ompl::base::State*, double>& last_valid) const {
  const Eigen::Vector3d a = toEigen(s1);
  const Eigen::Vector3d b = toEigen(s2);
  const double step = map_->motionResolution();
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    if (!map_->isPoseFree(a + t * (b - a))) {
      const double t_valid = std::max(0.0, static_cast<double>(i - 1) / n);
      if (last_valid.first != nullptr)
        si_->getStateSpace()->interpolate(s1, s2, t_valid, last_valid.first);
      last_valid.second = t_valid;
      return false;
    }
  }
  return true;
}

std::uint32_t LazyPrmStarGraph::add(const Eigen::Vector3d& p_W,
                                    std::vector<std::uint32_t>* neighbours,
                                    const ompl::base::State** state) {
  ompl::base::State* s = si_->allocState();
  auto* rs = s->as<ompl::base::RealVectorStateSpace::StateType>();
  for (int i = 0; i < 3; ++i) rs->values[i] = p_W[i];
  const Vertex m = addMilestone(s);
  // LazyPRM numbers its vertices only when it extracts a solution; number them on insertion so
  // the planner's arrays can mirror the graph.
  const std::uint32_t index = next_index_++;
  indexProperty_[m] = index;
  neighbours->clear();
  for (auto [it, end] = boost::out_edges(m, g_); it != end; ++it) {
    neighbours->push_back(static_cast<std::uint32_t>(indexProperty_[boost::target(*it, g_)]));
  }
  std::sort(neighbours->begin(), neighbours->end());
  *state = s;
  return index;
}

}  // namespace gs::planner::detail
