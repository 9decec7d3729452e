// Test helper: a hand-built occupancy grid implementing PlannerMap (sphere clearance by brute
// force, unknown cells count as obstacles), plus a 26-connected A* on the same grid that serves
// as the reference shortest path for roadmap tests.
#pragma once

#include "gs/planner/map_view.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <vector>

namespace gs::planner::test {

class GridMap final : public PlannerMap {
 public:
  enum Cell : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

  GridMap(const Eigen::Vector3d& min, const Eigen::Vector3i& dims, double voxel, double radius)
      : min_(min),
        dims_(dims),
        voxel_(voxel),
        radius_(radius),
        cells_(static_cast<std::size_t>(dims.prod()), kFree) {
    bounds_.min = min;
    bounds_.max = min + dims.cast<double>() * voxel;
  }

  void setBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Cell c) {
    for (int z = 0; z < dims_.z(); ++z)
      for (int y = 0; y < dims_.y(); ++y)
        for (int x = 0; x < dims_.x(); ++x) {
          const Eigen::Vector3d p = center({x, y, z});
          if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all())
            cells_[index({x, y, z})] = c;
        }
  }

  Cell cell(const Eigen::Vector3i& i) const {
    if ((i.array() < 0).any() || (i.array() >= dims_.array()).any()) return kUnknown;
    return static_cast<Cell>(cells_[index(i)]);
  }
  Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
    return ((p - min_) / voxel_).array().floor().cast<int>();
  }
  Eigen::Vector3d center(const Eigen::Vector3i& i) const {
    return min_ + (i.cast<double>() + Eigen::Vector3d::Constant(0.5)) * voxel_;
  }
  const Eigen::Vector3i& dims() const { return dims_; }

  bool isPoseFree(const Eigen::Vector3d& p) const override {
    if (!p.allFinite() || !bounds_.contains(p) || p.z() < min_altitude) return false;
    const Eigen::Vector3i lo = cellOf(p - Eigen::Vector3d::Constant(radius_));
    const Eigen::Vector3i hi = cellOf(p + Eigen::Vector3d::Constant(radius_));
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Eigen::Vector3i i(x, y, z);
          const bool inside = (i.array() >= 0).all() && (i.array() < dims_.array()).all();
          if (inside && cell(i) == kFree) continue;
          if (!inside) continue;  // outside the grid is handled by the bounds test above
          if ((center(i) - p).norm() <= radius_ + 0.5 * voxel_ * std::sqrt(3.0)) return false;
        }
    return true;
  }
  double motionResolution() const override { return 0.5 * voxel_; }
  bool isLineOfSightClear(const Eigen::Vector3d&, const mapping::GlobalVoxelIndex&) const override {
    return true;
  }
  const Aabb& bounds() const override { return bounds_; }
  double voxelSize() const override { return voxel_; }

  double min_altitude = 0.0;

 private:
  std::size_t index(const Eigen::Vector3i& i) const {
    return static_cast<std::size_t>(i.x() + dims_.x() * (i.y() + dims_.y() * i.z()));
  }

  Eigen::Vector3d min_;
  Eigen::Vector3i dims_;
  double voxel_;
  double radius_;
  std::vector<std::uint8_t> cells_;
  Aabb bounds_;
};

// 26-connected A* between the cells containing a and b, over cells whose centre is pose-free.
// Returns the path length from a to b (including the end offsets), or +inf.
inline double gridAStar(const GridMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3i d = map.dims();
  const auto n = static_cast<std::size_t>(d.prod());
  auto idx = [&](const Eigen::Vector3i& i) {
    return static_cast<std::size_t>(i.x() + d.x() * (i.y() + d.y() * i.z()));
  };
  std::vector<std::int8_t> free(n, -1);
  auto isFree = [&](const Eigen::Vector3i& i) {
    if ((i.array() < 0).any() || (i.array() >= d.array()).any()) return false;
    std::int8_t& f = free[idx(i)];
    if (f < 0) f = map.isPoseFree(map.center(i)) ? 1 : 0;
    return f == 1;
  };
  const Eigen::Vector3i s = map.cellOf(a), g = map.cellOf(b);
  if (!isFree(s) || !isFree(g)) return std::numeric_limits<double>::infinity();
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  auto h = [&](const Eigen::Vector3i& i) { return (map.center(i) - map.center(g)).norm(); };
  cost[idx(s)] = 0.0;
  open.emplace(h(s), idx(s));
  while (!open.empty()) {
    const std::size_t k = open.top().second;
    const double f = open.top().first;
    open.pop();
    const Eigen::Vector3i c(static_cast<int>(k % d.x()), static_cast<int>((k / d.x()) % d.y()),
                            static_cast<int>(k / (static_cast<std::size_t>(d.x()) * d.y())));
    if (f > cost[k] + h(c) + 1e-9) continue;
    if (c == g) {
      return cost[k] + (a - map.center(s)).norm() + (b - map.center(g)).norm();
    }
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy && !dz) continue;
          const Eigen::Vector3i nb = c + Eigen::Vector3i(dx, dy, dz);
          if (!isFree(nb)) continue;
          const double nc =
              cost[k] + map.voxelSize() * std::sqrt(double(dx * dx + dy * dy + dz * dz));
          if (nc < cost[idx(nb)]) {
            cost[idx(nb)] = nc;
            open.emplace(nc + h(nb), idx(nb));
          }
        }
  }
  return std::numeric_limits<double>::infinity();
}

// Every point of the polyline, sampled every `step` metres, is free.
inline bool polylineFree(const PlannerMap& map, const std::vector<Eigen::Vector3d>& pts,
                         double step) {
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double len = (pts[i + 1] - pts[i]).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int k = 0; k <= n; ++k) {
      if (!map.isPoseFree(pts[i] + (pts[i + 1] - pts[i]) * (double(k) / n))) return false;
    }
  }
  return true;
}

}  // namespace gs::planner::test
