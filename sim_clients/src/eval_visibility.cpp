#include "eval_visibility.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <deque>
#include <numbers>
#include <thread>

#include "geometry.h"

namespace gs::sim::detail {
namespace {

enum CellFlag : std::uint8_t {
  kSurface = 1,    // a triangle may pass through the cell
  kClear = 2,      // centre at least the collision radius from every surface
  kReachable = 4,  // clear and connected to the bounds' border through clear cells
  kExterior = 8,   // not surface and connected to the border through such cells
};

// A voxel grid over the bounds holding, per cell, its distance to the nearest surface (up to
// the collision radius) and the flags above.
class FreeSpaceGrid {
 public:
  FreeSpaceGrid(const Eigen::AlignedBox3f& bounds, float cell) : origin_(bounds.min()), c_(cell) {
    const Eigen::Vector3f size = bounds.sizes();
    n_ = (size / cell).array().ceil().cast<int>().max(1);
    flags_.assign(count(), 0);
  }

  std::size_t count() const { return static_cast<std::size_t>(n_.x()) * n_.y() * n_.z(); }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * n_.y() + j) * n_.x() + i;
  }
  Eigen::Vector3f centre(int i, int j, int k) const {
    return origin_ + c_ * Eigen::Vector3f(i + 0.5f, j + 0.5f, k + 0.5f);
  }
  // Flags of the cell holding p; -1 outside the grid.
  int flagsAt(const Eigen::Vector3f& p) const {
    const Eigen::Vector3f g = (p - origin_) / c_;
    const int i = static_cast<int>(std::floor(g.x())), j = static_cast<int>(std::floor(g.y())),
              k = static_cast<int>(std::floor(g.z()));
    if (i < 0 || j < 0 || k < 0 || i >= n_.x() || j >= n_.y() || k >= n_.z()) return -1;
    return flags_[index(i, j, k)];
  }

  void build(const TriangleMesh& mesh, float radius, int threads) {
    std::vector<float> dist(count(), radius);
    const float half_diag = 0.5f * std::sqrt(3.f) * c_;
    // Threads own disjoint z slabs, so no two write the same cell.
    auto slab = [&](int k0, int k1) {
      for (const auto& f : mesh.faces) {
        const Eigen::Vector3f& a = mesh.vertices[f[0]];
        const Eigen::Vector3f& b = mesh.vertices[f[1]];
        const Eigen::Vector3f& c = mesh.vertices[f[2]];
        const Eigen::Vector3f lo = a.cwiseMin(b).cwiseMin(c).array() - radius;
        const Eigen::Vector3f hi = a.cwiseMax(b).cwiseMax(c).array() + radius;
        const Eigen::Vector3i ilo = ((lo - origin_) / c_).array().floor().cast<int>().max(0);
        Eigen::Vector3i ihi = ((hi - origin_) / c_).array().floor().cast<int>();
        ihi = ihi.cwiseMin(n_ - Eigen::Vector3i::Ones());
        for (int k = std::max(ilo.z(), k0); k <= std::min(ihi.z(), k1 - 1); ++k) {
          for (int j = ilo.y(); j <= ihi.y(); ++j) {
            for (int i = ilo.x(); i <= ihi.x(); ++i) {
              const Eigen::Vector3f p = centre(i, j, k);
              const float d = (closestPointOnTriangle(p, a, b, c) - p).norm();
              float& slot = dist[index(i, j, k)];
              slot = std::min(slot, d);
            }
          }
        }
      }
    };
    const int nz = n_.z();
    threads = std::clamp(threads, 1, nz);
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t)
      pool.emplace_back(slab, nz * t / threads, nz * (t + 1) / threads);
    slab(0, nz / threads);
    for (auto& th : pool) th.join();
    for (std::size_t i = 0; i < count(); ++i) {
      flags_[i] = (dist[i] < half_diag ? kSurface : 0) | (dist[i] >= radius ? kClear : 0);
    }
    flood(kClear, kReachable);
    flood(kSurface, kExterior, true);
  }

 private:
  // Marks `mark` on every cell connected to the border through cells that have `through`
  // (or lack it, when `invert`).
  void flood(std::uint8_t through, std::uint8_t mark, bool invert = false) {
    auto passable = [&](std::size_t idx) {
      const bool has = (flags_[idx] & through) != 0;
      return (has != invert) && (flags_[idx] & mark) == 0;
    };
    std::deque<Eigen::Vector3i> queue;
    for (int k = 0; k < n_.z(); ++k) {
      for (int j = 0; j < n_.y(); ++j) {
        for (int i = 0; i < n_.x(); ++i) {
          const bool border =
              i == 0 || j == 0 || k == 0 || i == n_.x() - 1 || j == n_.y() - 1 || k == n_.z() - 1;
          if (!border) continue;
          const std::size_t idx = index(i, j, k);
          if (passable(idx)) {
            flags_[idx] |= mark;
            queue.emplace_back(i, j, k);
          }
        }
      }
    }
    static const int kNb[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                  {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
    while (!queue.empty()) {
      const Eigen::Vector3i c = queue.front();
      queue.pop_front();
      for (const auto& d : kNb) {
        const Eigen::Vector3i q = c + Eigen::Vector3i(d[0], d[1], d[2]);
        if ((q.array() < 0).any() || (q.array() >= n_.array()).any()) continue;
        const std::size_t idx = index(q.x(), q.y(), q.z());
        if (!passable(idx)) continue;
        flags_[idx] |= mark;
        queue.push_back(q);
      }
    }
  }

  Eigen::Vector3f origin_;
  float c_;
  Eigen::Vector3i n_;
  std::vector<std::uint8_t> flags_;
};

// Ray/box slab test: parameter interval of p + t d inside the box.
bool clipToBox(const Eigen::AlignedBox3f& box, const Eigen::Vector3f& p, const Eigen::Vector3f& d,
               float& t0, float& t1) {
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-9f) {
      if (p[a] < box.min()[a] || p[a] > box.max()[a]) return false;
      continue;
    }
    float ta = (box.min()[a] - p[a]) / d[a], tb = (box.max()[a] - p[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

class SideTester {
 public:
  SideTester(const RaycastScene& scene, const FreeSpaceGrid& grid, const VisibilityParams& prm)
      : scene_(scene), grid_(grid), prm_(prm), sin_max_(std::sin(prm.max_elevation_rad)) {
    // Directions spread evenly over the band of elevations the horizontal camera can see.
    const int m = std::max(prm.directions, 4);
    const float golden = std::numbers::pi_v<float> * (3.f - std::sqrt(5.f));
    for (int i = 0; i < m; ++i) {
      const float z = sin_max_ * (1.f - 2.f * (i + 0.5f) / m);
      const float r = std::sqrt(1.f - z * z);
      dirs_.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
    }
  }

  bool visible(const Eigen::Vector3f& p, const Eigen::Vector3f& n) const {
    if (sealed(p, n)) return false;
    // The direction nearest the normal that the camera's elevation limit allows, first.
    if (std::abs(n.z()) <= sin_max_) {
      if (tryDirection(p, n, n)) return true;
    } else {
      const Eigen::Vector2f h = n.head<2>();
      if (h.norm() > 1e-3f) {
        const float cz = std::sqrt(1.f - sin_max_ * sin_max_);
        const Eigen::Vector3f d0(cz * h.x() / h.norm(), cz * h.y() / h.norm(),
                                 std::copysign(sin_max_, n.z()));
        if (tryDirection(p, n, d0)) return true;
      }
    }
    for (const auto& d : dirs_) {
      if (d.dot(n) > 0.087f && tryDirection(p, n, d)) return true;  // not grazing (> 5 deg)
    }
    return false;
  }

 private:
  // True when the air just off this side is enclosed (no path to the border): no camera can be
  // there, nor see into it.
  bool sealed(const Eigen::Vector3f& p, const Eigen::Vector3f& n) const {
    const float step = 0.5f * prm_.cell;
    for (int s = 1; s <= 8; ++s) {
      const int f = grid_.flagsAt(p + n * (step * s));
      if (f < 0) return false;
      if (f & kSurface) continue;
      return (f & kExterior) == 0;
    }
    return false;
  }

  bool tryDirection(const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                    const Eigen::Vector3f& d) const {
    const float cos_e = std::sqrt(std::max(1e-6f, 1.f - d.z() * d.z()));
    float t0 = prm_.min_range / cos_e, t1 = prm_.max_range / cos_e;  // depth z = t cos(e)
    if (!clipToBox(prm_.bounds, p, d, t0, t1)) return false;
    Ray ray;
    ray.origin = p + n * 2e-3f;
    ray.direction = d;
    ray.t_far = t1;
    const RayHit hit = scene_.intersect(ray);
    if (hit.hit()) t1 = std::min(t1, hit.t - prm_.collision_radius);
    const float step = 0.5f * prm_.cell;
    for (float t = t0; t <= t1; t += step) {
      const int f = grid_.flagsAt(p + d * t);
      if (f > 0 && (f & kReachable)) return true;
    }
    return false;
  }

  const RaycastScene& scene_;
  const FreeSpaceGrid& grid_;
  const VisibilityParams& prm_;
  float sin_max_;
  std::vector<Eigen::Vector3f> dirs_;
};

}  // namespace

protocol::Result<std::vector<EvalSample>> visibleSides(const RaycastScene& gt,
                                                       const std::vector<SurfacePoint>& points,
                                                       const VisibilityParams& prm) {
  if (prm.bounds.isEmpty() || (prm.bounds.sizes().array() <= 0.f).any()) {
    return protocol::makeError("bounds", "empty evaluation bounds");
  }
  const double cells = (prm.bounds.sizes() / prm.cell).prod();
  if (cells > 4e8) {
    return protocol::makeError("bounds", "free-space grid too large (" +
                                             std::to_string(static_cast<long long>(cells)) +
                                             " cells); use smaller bounds or a coarser cell");
  }
  FreeSpaceGrid grid(prm.bounds, prm.cell);
  grid.build(gt.mesh(), prm.collision_radius, prm.threads);
  const SideTester tester(gt, grid, prm);

  // Two slots per point (front, back side); filled in parallel, compacted in order.
  std::vector<std::uint8_t> seen(points.size() * 2, 0);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    constexpr std::size_t kChunk = 512;
    for (;;) {
      const std::size_t begin = next.fetch_add(kChunk);
      if (begin >= points.size()) return;
      const std::size_t end = std::min(points.size(), begin + kChunk);
      for (std::size_t i = begin; i < end; ++i) {
        const auto& pt = points[i];
        seen[2 * i] = tester.visible(pt.position, pt.normal);
        seen[2 * i + 1] = tester.visible(pt.position, -pt.normal);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < prm.threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();

  std::vector<EvalSample> out;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int side = 0; side < 2; ++side) {
      if (!seen[2 * i + side]) continue;
      EvalSample s;
      s.position = points[i].position;
      s.normal = side == 0 ? points[i].normal : Eigen::Vector3f(-points[i].normal);
      out.push_back(s);
    }
  }
  return out;
}

}  // namespace gs::sim::detail
