// Private helpers of the roadmap: validity flags, neighbour grids, segment–sphere tests.
#pragma once

#include "gs/mapping/types.h"
#include "gs/planner/roadmap/roadmap.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <unordered_map>
#include <vector>

namespace gs::planner::detail {

constexpr std::uint8_t kUnknown = 0;
constexpr std::uint8_t kValid = 1;
constexpr std::uint8_t kInvalid = 2;
constexpr std::uint32_t kOverlayBit = 0x80000000u;  // edge ids with this bit are query edges
constexpr double kGridCell = 4.0;                   // [m] milestone neighbour grid

// Contiguous array of atomic validity flags. Grows only in the single-threaded phases (adding
// milestones or queries); searches running in parallel only load and store elements.
class AtomicFlags {
 public:
  std::size_t size() const { return size_; }
  std::atomic<std::uint8_t>& operator[](std::size_t i) const { return data_[i]; }
  void emplace_back(std::uint8_t v) {
    if (size_ == capacity_) {
      const std::size_t cap = std::max<std::size_t>(1024, 2 * capacity_);
      std::unique_ptr<std::atomic<std::uint8_t>[]> grown(new std::atomic<std::uint8_t>[cap]);
      for (std::size_t i = 0; i < size_; ++i) grown[i].store(data_[i].load());
      data_ = std::move(grown);
      capacity_ = cap;
    }
    data_[size_++].store(v);
  }
  void pop_back() { --size_; }
  void clear() { size_ = 0; }
  void fill(std::uint8_t v) {
    for (std::size_t i = 0; i < size_; ++i) data_[i].store(v);
  }
  std::size_t count(std::uint8_t v) const {
    std::size_t n = 0;
    for (std::size_t i = 0; i < size_; ++i) n += data_[i].load() == v;
    return n;
  }

 private:
  std::unique_ptr<std::atomic<std::uint8_t>[]> data_;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
};

struct Adjacent {
  std::uint32_t to;
  std::uint32_t edge;
  double length;  // copied here so a search touches one array per relaxation
};

struct Edge {
  std::uint32_t a;
  std::uint32_t b;
  double length;
};

inline mapping::Index3 cellOf(const Eigen::Vector3d& p, double cell) {
  return {static_cast<int>(std::floor(p.x() / cell)), static_cast<int>(std::floor(p.y() / cell)),
          static_cast<int>(std::floor(p.z() / cell))};
}

using Grid = std::unordered_map<mapping::Index3, std::vector<std::uint32_t>, mapping::Index3Hash>;

template <typename F>  // F(std::uint32_t id)
void forEachInRadius(const Grid& grid, const Eigen::Vector3d& p, double radius, double cell,
                     F&& f) {
  const mapping::Index3 lo = cellOf(p - Eigen::Vector3d::Constant(radius), cell);
  const mapping::Index3 hi = cellOf(p + Eigen::Vector3d::Constant(radius), cell);
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const auto it = grid.find(mapping::Index3(x, y, z));
        if (it == grid.end()) continue;
        for (std::uint32_t id : it->second) f(id);
      }
}

inline double segmentPointDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

inline bool clearOfObstacles(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             std::span<const SphereObstacle> obstacles) {
  for (const auto& o : obstacles) {
    if (segmentPointDistance(a, b, o.center_W) < o.radius) return false;
  }
  return true;
}

// The region grow() samples when sampling only what the map has observed: the observed box
// grown by `margin`, clipped to the bounds, and never smaller than what was sampled before
// (`sampled`, null when nothing was).
inline Aabb samplingRegion(const Aabb& bounds, const Aabb& observed, double margin,
                           const Aabb* sampled) {
  const Eigen::Vector3d m = Eigen::Vector3d::Constant(margin);
  Aabb r;
  r.min = (observed.min - m).cwiseMax(bounds.min);
  r.max = (observed.max + m).cwiseMin(bounds.max).cwiseMax(r.min);
  if (sampled != nullptr) {
    r.min = r.min.cwiseMin(sampled->min);
    r.max = r.max.cwiseMax(sampled->max);
  }
  return r;
}

}  // namespace gs::planner::detail
