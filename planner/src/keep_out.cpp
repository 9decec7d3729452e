#include "keep_out.h"

#include "roadmap/roadmap_detail.h"

namespace gs::planner {

namespace {
// [m] how far inside its own distance a UAV already within a keep-out may not go.
constexpr double kLeaveMargin = 5e-4;  // inside the separation check's own 1e-3
}  // namespace

int KeepOutSpheres::containing(const Eigen::Vector3d& p_W) const {
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    if ((p_W - spheres[i].center_W).norm() < spheres[i].radius) return static_cast<int>(i);
  }
  return -1;
}

int KeepOutSpheres::crossedBy(std::span<const Eigen::Vector3d> polyline_W) const {
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    for (std::size_t k = 0; k + 1 < polyline_W.size(); ++k) {
      if (detail::segmentPointDistance(polyline_W[k], polyline_W[k + 1], spheres[i].center_W) <
          spheres[i].radius) {
        return static_cast<int>(i);
      }
    }
  }
  return -1;
}

KeepOutSpheres keepOutSpheresFor(std::span<const KeepOut> keep_out, uint32_t self,
                                 const Eigen::Vector3d& start_W) {
  KeepOutSpheres out;
  for (const auto& k : keep_out) {
    if (k.uav_id == self) continue;
    double radius = k.radius;
    const double d = (start_W - k.center_W).norm();
    if (d <= radius) radius = d - kLeaveMargin;
    if (radius <= 0.0) continue;
    out.spheres.push_back({k.center_W, radius});
    out.lasting.push_back(k.lasting ? 1 : 0);
  }
  return out;
}

}  // namespace gs::planner
