// Value types shared by the planner stages, and the parallel-for hook through which callers lend
// the planner their threads (the planner owns none: DESIGN "planner does no I/O, owns no threads").
#pragma once

#include "gs/mapping/types.h"

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <functional>

namespace gs::planner {

using Status = mapping::Status;
using ErrorCode = mapping::ErrorCode;
using Aabb = mapping::Aabb;

// 4-DoF UAV / camera pose: position in the world frame and yaw about +z (camera horizontal).
struct Pose4 {
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();
  double yaw = 0.0;  // [rad], 0 = looking along +x
};

inline bool isFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Runs body(i) for every i in [0, count), possibly concurrently; returns when all are done.
// body must only write to per-index outputs. An empty ParallelFor means "run serially".
using ParallelFor =
    std::function<void(std::size_t count, const std::function<void(std::size_t)>& body)>;

inline void runParallel(const ParallelFor& parallel_for, std::size_t count,
                        const std::function<void(std::size_t)>& body) {
  if (parallel_for && count > 1) {
    parallel_for(count, body);
  } else {
    for (std::size_t i = 0; i < count; ++i) body(i);
  }
}

// Wraps an angle into (-pi, pi].
inline double wrapAngle(double a) {
  constexpr double kPi = 3.14159265358979323846;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

}  // namespace gs::planner
