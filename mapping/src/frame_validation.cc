// TsdfIntegrator::validate: every check of a frame before any of it touches the map.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "gs/mapping/tsdf_integrator.h"

namespace gs::mapping {
namespace {

// Whole-image checks of validate(): the index of the first bad pixel, n if none. One
// branch-free pass that vectorises decides; the bad pixel is looked for only to name it. (Out of
// line: inlined into validate(), GCC deemed the loops cold and left them scalar.)
[[gnu::noinline]] std::size_t firstAbove(const std::uint16_t* depth, std::size_t n,
                                         std::uint16_t limit) {
  unsigned any = 0;
  for (std::size_t i = 0; i < n; ++i) any |= depth[i] > limit;
  if (!any) return n;
  return static_cast<std::size_t>(
      std::find_if(depth, depth + n, [limit](std::uint16_t d) { return d > limit; }) - depth);
}

// NaN compares false both ways, so it passes.
[[gnu::noinline]] std::size_t firstOutside(const float* depth, std::size_t n, float max_m) {
  auto outside = [max_m](float d) { return (d < 0.0f) | (d > max_m); };
  unsigned any = 0;
  for (std::size_t i = 0; i < n; ++i) any |= outside(depth[i]);
  if (!any) return n;
  return static_cast<std::size_t>(std::find_if(depth, depth + n, outside) - depth);
}

bool isOrthonormal(const Eigen::Matrix3d& R) {
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-4 &&
         R.determinant() > 0.0;
}

}  // namespace

Status TsdfIntegrator::validate(const DepthFrame& f, const Config& config) {
  if (!f.T_W_C.matrix().allFinite()) {
    return Status::error(ErrorCode::kBadPose, "pose: T_W_C contains NaN/Inf");
  }
  if (!isOrthonormal(f.T_W_C.linear())) {
    return Status::error(ErrorCode::kBadPose,
                         "pose: rotation is not orthonormal (non-unit quaternion?)");
  }
  const Eigen::RowVector4d last = f.T_W_C.matrix().row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    return Status::error(ErrorCode::kBadPose, "pose: last row of T_W_C is not [0 0 0 1]");
  }
  const CameraIntrinsics& k = f.intrinsics;
  if (!(std::isfinite(k.fx) && std::isfinite(k.fy) && k.fx > 0.0 && k.fy > 0.0)) {
    return Status::error(ErrorCode::kBadIntrinsics, "intrinsics: fx and fy must be > 0 and finite");
  }
  if (!(std::isfinite(k.cx) && std::isfinite(k.cy))) {
    return Status::error(ErrorCode::kBadIntrinsics, "intrinsics: cx/cy are not finite");
  }
  if (!(std::isfinite(k.min_range) && std::isfinite(k.max_range) && k.min_range >= 0.0 &&
        k.max_range > k.min_range && k.max_range <= config.max_sane_depth)) {
    return Status::error(ErrorCode::kBadIntrinsics,
                         "intrinsics: need 0 <= min_range < max_range <= max_sane_depth");
  }
  if (f.width <= 0 || f.height <= 0 || f.width > 100000 || f.height > 100000) {
    return Status::error(ErrorCode::kSizeMismatch, "size: width and height must be positive");
  }
  const std::size_t n = static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height);
  const bool has_mm = !f.depth_mm.empty();
  const bool has_m = !f.depth_m.empty();
  if (has_mm == has_m) {
    return Status::error(ErrorCode::kSizeMismatch,
                         "size: exactly one of depth_mm / depth_m must be given");
  }
  const std::size_t got = has_mm ? f.depth_mm.size() : f.depth_m.size();
  if (got != n) {
    return Status::error(
        ErrorCode::kSizeMismatch,
        "size: depth has " + std::to_string(got) + " values, width*height is " + std::to_string(n));
  }
  if (has_mm) {
    const double max_mm = config.max_sane_depth * 1000.0;
    const std::uint16_t limit =
        max_mm >= 65535.0 ? std::uint16_t{65535} : static_cast<std::uint16_t>(std::floor(max_mm));
    const std::size_t i = firstAbove(f.depth_mm.data(), n, limit);
    if (i < n) {
      return Status::error(ErrorCode::kBadDepth, "depth: pixel " + std::to_string(i) + " is " +
                                                     std::to_string(f.depth_mm[i]) +
                                                     " mm, beyond max_sane_depth");
    }
  } else {
    float max_m = static_cast<float>(config.max_sane_depth);  // the largest float <= it
    if (static_cast<double>(max_m) > config.max_sane_depth) max_m = std::nextafter(max_m, 0.0f);
    // NaN means no return; anything else must lie in [0, max_sane_depth] (Inf does not).
    const std::size_t i = firstOutside(f.depth_m.data(), n, max_m);
    if (i < n) {
      return Status::error(ErrorCode::kBadDepth, "depth: pixel " + std::to_string(i) + " is " +
                                                     std::to_string(f.depth_m[i]) +
                                                     " m (negative, Inf or beyond sane)");
    }
  }
  return Status::success();
}

}  // namespace gs::mapping
