// Gain by ray tracing (paper IV-B, eq. 1): C_q is the set of ISEs a pose sees — inside the
// camera frustum and range, with a line of sight through the voxel grid that no occupied voxel
// blocks.
//
// Unknown voxels on the way do NOT block the line of sight. Every ISE borders unknown space by
// definition, so rays towards it routinely graze unknown voxels near the surface; treating them
// as opaque would make most ISEs invisible from everywhere and starve the planner. Counting them
// as transparent is the optimistic choice the paper makes (only occupied voxels block), and the
// error is self-correcting: a pose whose view turns out to be blocked by unknown-then-occupied
// space is re-evaluated on the next round with the updated map.
#pragma once

#include "gs/planner/camera_model.h"
#include "gs/planner/common.h"
#include "gs/planner/map_view.h"
#include "gs/planner/viewpoints/viewpoints.h"

#include <cstdint>
#include <span>
#include <vector>

namespace gs::planner {

struct GainConfig {
  CameraModel camera;
  double fov_margin_deg = 0.0;  // shrink the image by this much when counting
};

// Spatial index over an ISE list so each pose only tests the ISEs within camera range.
class IseIndex {
 public:
  IseIndex(std::span<const IseInput> ises, double cell_size);
  template <typename F>  // F(std::uint32_t ise)
  void forEachWithin(const Eigen::Vector3d& p_W, double radius, F&& f) const;
  std::span<const IseInput> ises() const { return ises_; }

 private:
  std::span<const IseInput> ises_;
  double cell_;
  std::vector<std::uint32_t> order_;  // ISE indices sorted by cell
  struct Cell {
    mapping::Index3 key;
    std::uint32_t begin, end;
  };
  std::vector<Cell> cells_;  // sorted by key (Index3Less)
  const Cell* find(const mapping::Index3& key) const;
};

// C_q for every pose: sorted ISE indices. Parallel over poses with parallel_for.
std::vector<std::vector<std::uint32_t>> visibleIses(const PlannerMap& map,
                                                    std::span<const IseInput> ises,
                                                    std::span<const Pose4> poses,
                                                    const GainConfig& config,
                                                    const ParallelFor& parallel_for = {});

// |C_u| for the union of the given per-pose sets (C_u = ∪ C_q).
std::size_t unionSize(std::span<const std::vector<std::uint32_t>* const> sets);

// g(u) = |C_u| / |C|; 0 when there are no ISEs.
inline double clusterGain(std::size_t covered, std::size_t total) {
  return total == 0 ? 0.0 : static_cast<double>(covered) / static_cast<double>(total);
}

template <typename F>
void IseIndex::forEachWithin(const Eigen::Vector3d& p_W, double radius, F&& f) const {
  auto cellOf = [&](double v) { return static_cast<int>(std::floor(v / cell_)); };
  const double r2 = radius * radius;
  for (int z = cellOf(p_W.z() - radius); z <= cellOf(p_W.z() + radius); ++z)
    for (int y = cellOf(p_W.y() - radius); y <= cellOf(p_W.y() + radius); ++y)
      for (int x = cellOf(p_W.x() - radius); x <= cellOf(p_W.x() + radius); ++x) {
        const Cell* c = find(mapping::Index3(x, y, z));
        if (c == nullptr) continue;
        for (std::uint32_t k = c->begin; k < c->end; ++k) {
          const std::uint32_t i = order_[k];
          if ((ises_[i].position_W - p_W).squaredNorm() <= r2) f(i);
        }
      }
}

}  // namespace gs::planner
