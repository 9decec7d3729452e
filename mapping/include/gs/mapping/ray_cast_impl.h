// Template implementation of traverseGrid (included by ray_cast.h).
#pragma once

#include <cmath>
#include <limits>

namespace gs::mapping {

template <typename Visit>
void traverseGrid(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double cell, Visit&& visit) {
  const Eigen::Vector3d d = b - a;
  const double length = d.norm();
  const double inv_cell = 1.0 / cell;
  Index3 idx(static_cast<int>(std::floor(a.x() * inv_cell)),
             static_cast<int>(std::floor(a.y() * inv_cell)),
             static_cast<int>(std::floor(a.z() * inv_cell)));
  if (!(length > 0.0)) {
    visit(idx, 0.0, 0.0);
    return;
  }
  const Eigen::Vector3d dir = d / length;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Index3 step;
  Eigen::Vector3d t_max, t_delta;
  for (int i = 0; i < 3; ++i) {
    if (dir[i] > 0.0) {
      step[i] = 1;
      t_delta[i] = cell / dir[i];
      t_max[i] = ((idx[i] + 1) * cell - a[i]) / dir[i];
    } else if (dir[i] < 0.0) {
      step[i] = -1;
      t_delta[i] = -cell / dir[i];
      t_max[i] = (idx[i] * cell - a[i]) / dir[i];
    } else {
      step[i] = 0;
      t_delta[i] = kInf;
      t_max[i] = kInf;
    }
  }
  double t = 0.0;
  while (true) {
    int axis = 0;
    if (t_max[1] < t_max[axis]) axis = 1;
    if (t_max[2] < t_max[axis]) axis = 2;
    const double t_exit = t_max[axis] < length ? t_max[axis] : length;
    if (!visit(static_cast<const Index3&>(idx), t, t_exit)) return;
    if (t_max[axis] >= length) return;
    t = t_max[axis];
    idx[axis] += step[axis];
    t_max[axis] += t_delta[axis];
  }
}

}  // namespace gs::mapping
