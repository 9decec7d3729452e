// The depth camera as the planner models it: horizontal (4-DoF pose), pinhole frustum of the
// given FOV, useful between min_range and max_range (Table I: 90°×60°, [1.6, 8] m).
#pragma once

#include "gs/planner/common.h"

#include <cmath>

namespace gs::planner {

struct CameraModel {
  double horizontal_fov_deg = 90.0;
  double vertical_fov_deg = 60.0;
  double min_range = 1.6;  // [m] depth along the optical axis
  double max_range = 8.0;  // [m] Euclidean distance (>= depth: conservative)

  // The FOV of a pinhole image of width x height pixels with focal lengths fx, fy [px].
  static CameraModel fromPinhole(int width, int height, double fx, double fy, double min_range_m,
                                 double max_range_m) {
    constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
    CameraModel c;
    c.horizontal_fov_deg = 2.0 * std::atan(0.5 * width / fx) * kRadToDeg;
    c.vertical_fov_deg = 2.0 * std::atan(0.5 * height / fy) * kRadToDeg;
    c.min_range = min_range_m;
    c.max_range = max_range_m;
    return c;
  }

  bool valid() const {
    return horizontal_fov_deg > 0.0 && horizontal_fov_deg < 180.0 && vertical_fov_deg > 0.0 &&
           vertical_fov_deg < 180.0 && min_range >= 0.0 && max_range > min_range;
  }

  // p_W projects inside the image shrunk by margin_deg on every side, and is within range.
  bool sees(const Pose4& pose, const Eigen::Vector3d& p_W, double margin_deg = 0.0) const {
    constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
    const Eigen::Vector3d d = p_W - pose.position_W;
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    const double z_c = c * d.x() + s * d.y();  // forward
    const double x_c = s * d.x() - c * d.y();  // right
    const double y_c = -d.z();                 // down
    if (!(z_c >= min_range) || !(d.norm() <= max_range)) return false;
    const double th = std::tan((0.5 * horizontal_fov_deg - margin_deg) * kDegToRad);
    const double tv = std::tan((0.5 * vertical_fov_deg - margin_deg) * kDegToRad);
    return std::abs(x_c) <= th * z_c && std::abs(y_c) <= tv * z_c;
  }
};

}  // namespace gs::planner
