// Shared value types of the mapping library: grid indices, boxes, camera model, depth frames
// and the Status returned by every operation that can refuse its input.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>

namespace gs::mapping {

// Integer grid index. Used both for blocks (BlockIndex) and for voxels addressed globally
// (GlobalVoxelIndex: voxel i covers [i·r_v, (i+1)·r_v) on each axis, world frame).
using Index3 = Eigen::Vector3i;
using BlockIndex = Index3;
using GlobalVoxelIndex = Index3;

struct Index3Hash {
  std::size_t operator()(const Index3& i) const noexcept {
    // Large odd primes spread neighbouring indices over the table (Teschner et al. 2003).
    const auto x = static_cast<std::uint64_t>(static_cast<std::uint32_t>(i.x()));
    const auto y = static_cast<std::uint64_t>(static_cast<std::uint32_t>(i.y()));
    const auto z = static_cast<std::uint64_t>(static_cast<std::uint32_t>(i.z()));
    return static_cast<std::size_t>((x * 73856093ULL) ^ (y * 19349669ULL) ^ (z * 83492791ULL));
  }
};

// Strict weak order on indices (z, then y, then x) so that every output listing blocks or
// voxels is sorted the same way on every run.
struct Index3Less {
  bool operator()(const Index3& a, const Index3& b) const noexcept {
    if (a.z() != b.z()) return a.z() < b.z();
    if (a.y() != b.y()) return a.y() < b.y();
    return a.x() < b.x();
  }
};

// Axis-aligned box in the world frame (metres). The default box contains everything.
struct Aabb {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());

  bool contains(const Eigen::Vector3d& p_W) const {
    return (p_W.array() >= min.array()).all() && (p_W.array() <= max.array()).all();
  }
};

// Pinhole camera, optical frame (x right, y down, z forward), depths in metres.
struct CameraIntrinsics {
  double fx = 376.0;
  double fy = 376.0;
  double cx = 376.0;
  double cy = 217.0;
  double min_range = 0.1;  // returns closer than this are ignored
  double max_range = 8.0;  // returns farther, and no-returns, clear free space up to here
};

// One depth image with its pose. Non-owning: the spans must outlive the integrate() call.
// Exactly one of depth_mm / depth_m is non-empty. Depth is the z coordinate in the optical
// frame (not the ray length); 0 (or NaN for float) means "no return".
struct DepthFrame {
  int width = 0;
  int height = 0;
  std::span<const std::uint16_t> depth_mm;
  std::span<const float> depth_m;
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();  // world <- camera optical frame
};

enum class ErrorCode {
  kOk = 0,
  kBadPose,
  kBadIntrinsics,
  kSizeMismatch,
  kBadDepth,
  kBadArgument,
  kIo,
  kFormat,
};

// Result of an operation that may refuse its input. On error, message names the problem
// (e.g. "pose: rotation is not orthonormal") and nothing was modified.
struct Status {
  ErrorCode code = ErrorCode::kOk;
  std::string message;

  bool ok() const { return code == ErrorCode::kOk; }
  static Status success() { return {}; }
  static Status error(ErrorCode c, std::string msg) { return {c, std::move(msg)}; }
};

// Builds T_W_C from a position and a quaternion, refusing NaN/Inf and quaternions whose norm
// differs from 1 by more than 1e-3 (a non-unit quaternion would silently scale the frame).
Status makePose(const Eigen::Vector3d& t_W_C, const Eigen::Quaterniond& q_W_C,
                Eigen::Isometry3d* T_W_C);

}  // namespace gs::mapping
