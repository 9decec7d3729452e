// Analytic depth renderer for mapping tests: ray–primitive intersection with planes, spheres
// and axis-aligned boxes, independent of the simulator's renderer. Produces noise-free depth
// frames (z in the optical frame, 0 = no return) and the exact signed distance of the scene.
#pragma once

#include "gs/mapping/types.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace gs::mapping::testing {

struct Plane {
  Eigen::Vector3d n;  // unit normal, pointing to free space
  double d;           // n·x = d on the plane
};
struct Sphere {
  Eigen::Vector3d c;
  double r;
};
struct Box {
  Eigen::Vector3d lo, hi;
};

class AnalyticScene {
 public:
  std::vector<Plane> planes;
  std::vector<Sphere> spheres;
  std::vector<Box> boxes;

  // Ray length to the first hit along unit dir, or +inf.
  double intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& dir) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Plane& p : planes) {
      const double den = p.n.dot(dir);
      if (std::abs(den) < 1e-12) continue;
      const double t = (p.d - p.n.dot(o)) / den;
      if (t > 1e-9) best = std::min(best, t);
    }
    for (const Sphere& s : spheres) {
      const Eigen::Vector3d oc = o - s.c;
      const double b = oc.dot(dir);
      const double c = oc.squaredNorm() - s.r * s.r;
      const double disc = b * b - c;
      if (disc < 0) continue;
      const double sq = std::sqrt(disc);
      double t = -b - sq;
      if (t <= 1e-9) t = -b + sq;
      if (t > 1e-9) best = std::min(best, t);
    }
    for (const Box& bx : boxes) {
      double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
      bool miss = false;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(dir[a]) < 1e-15) {
          if (o[a] < bx.lo[a] || o[a] > bx.hi[a]) miss = true;
          continue;
        }
        double ta = (bx.lo[a] - o[a]) / dir[a], tb = (bx.hi[a] - o[a]) / dir[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (!miss && t1 >= t0 && t0 > 1e-9) best = std::min(best, t0);
    }
    return best;
  }

  // Exact signed distance for a single primitive; min over primitives for a union (exact
  // outside, and near each surface when primitives do not touch).
  double signedDistance(const Eigen::Vector3d& x) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Plane& p : planes) best = std::min(best, p.n.dot(x) - p.d);
    for (const Sphere& s : spheres) best = std::min(best, (x - s.c).norm() - s.r);
    for (const Box& bx : boxes) {
      const Eigen::Vector3d c = 0.5 * (bx.lo + bx.hi), h = 0.5 * (bx.hi - bx.lo);
      const Eigen::Vector3d q = (x - c).cwiseAbs() - h;
      const double outside = q.cwiseMax(0.0).norm();
      const double inside = std::min(q.maxCoeff(), 0.0);
      best = std::min(best, outside + inside);
    }
    return best;
  }
};

// Camera at `eye` looking at `target` with the image x axis horizontal (4-DoF UAV camera).
inline Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

struct RenderedFrame {
  std::vector<float> depth_m;
  DepthFrame frame;  // views depth_m; do not copy the RenderedFrame after taking frame
};

inline CameraIntrinsics defaultIntrinsics(int w, int h, double f, double min_r, double max_r) {
  return {f, f, w / 2.0, h / 2.0, min_r, max_r};
}

// Renders z-depth; hits beyond max_range or misses give 0 (no return).
inline void render(const AnalyticScene& scene, const Eigen::Isometry3d& T_W_C,
                   const CameraIntrinsics& k, int w, int h, RenderedFrame* out) {
  out->depth_m.assign(static_cast<std::size_t>(w) * h, 0.0f);
  const Eigen::Vector3d o = T_W_C.translation();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d ray_C((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const double n = ray_C.norm();
      const Eigen::Vector3d dir_W = T_W_C.linear() * (ray_C / n);
      const double t = scene.intersect(o, dir_W);
      const double z = t / n;
      if (std::isfinite(t) && z <= k.max_range) {
        out->depth_m[static_cast<std::size_t>(v) * w + u] = static_cast<float>(z);
      }
    }
  }
  out->frame.width = w;
  out->frame.height = h;
  out->frame.depth_m = out->depth_m;
  out->frame.depth_mm = {};
  out->frame.intrinsics = k;
  out->frame.T_W_C = T_W_C;
}

}  // namespace gs::mapping::testing
