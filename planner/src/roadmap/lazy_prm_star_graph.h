// Private: OMPL's LazyPRMstar opened up so the planner can grow its roadmap with its own seeded
// samples and search the graph itself (many sources, many goals) instead of running one OMPL
// query per pair. Validity goes through OMPL's SpaceInformation, backed by the PlannerMap.
#pragma once

#include "gs/planner/map_view.h"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace gs::planner::detail {

class MapStateValidityChecker : public ompl::base::StateValidityChecker {
 public:
  MapStateValidityChecker(const ompl::base::SpaceInformationPtr& si, const PlannerMap* map)
      : ompl::base::StateValidityChecker(si), map_(map) {}
  bool isValid(const ompl::base::State* state) const override;

 private:
  const PlannerMap* map_;
};

// Discrete motion check at the map's motion resolution (<= r_v/2).
class MapMotionValidator : public ompl::base::MotionValidator {
 public:
  MapMotionValidator(const ompl::base::SpaceInformationPtr& si, const PlannerMap* map)
      : ompl::base::MotionValidator(si), map_(map) {}
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;

 private:
  const PlannerMap* map_;
};

Eigen::Vector3d toEigen(const ompl::base::State* state);

class LazyPrmStarGraph : public ompl::geometric::LazyPRMstar {
 public:
  explicit LazyPrmStarGraph(const ompl::base::SpaceInformationPtr& si)
      : ompl::geometric::LazyPRMstar(si) {}
  // OMPL 1.5's ~LazyPRM leaves the milestones' states allocated (LeakSanitizer: 40 bytes a
  // milestone); freeMemory() frees them with the graph.
  ~LazyPrmStarGraph() override { freeMemory(); }

  // Adds a milestone at p_W; OMPL connects it to its k nearest milestones (no collision check).
  // Returns the new milestone's index (0, 1, 2, ... in insertion order), fills the indices of
  // the milestones it was connected to and the OMPL state now owned by the graph.
  std::uint32_t add(const Eigen::Vector3d& p_W, std::vector<std::uint32_t>* neighbours,
                    const ompl::base::State** state);

 private:
  std::uint32_t next_index_ = 0;
};

}  // namespace gs::planner::detail
