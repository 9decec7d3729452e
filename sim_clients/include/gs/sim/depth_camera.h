#pragma once
// Simulated stereo depth camera: a pinhole ray-cast against the ground-truth scene, stereo
// noise sigma(z) = e_d z^2 / (f B), then a 3x3 smoothing that only averages valid pixels.
// Depth is z along the optical axis. A pixel that sees nothing within max_range is 0 (no
// return: the station may carve free space along it to max range). A pixel whose surface is
// nearer than min_range is kTooNearDepth, a value below min range (as ZED's TOO_CLOSE): the
// station must use no part of that ray, since free space carved along it would cut through
// the very surface it could not measure.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "gs/protocol/scenario.h"
#include "gs/sim/raycast_scene.h"

namespace gs::sim {

// The depth reported for a return nearer than min range (1 mm once encoded on the wire).
inline constexpr float kTooNearDepth = 1e-3f;

struct DepthCameraConfig {
  int width = 752;
  int height = 434;
  double fx = 376.0, fy = 376.0;
  double cx = 375.5, cy = 216.5;            // principal point (px); pixel centres are integers
  double min_range = 1.6, max_range = 8.0;  // m, on depth z
  double e_d = 0.1;                         // disparity error (px)
  double baseline = 0.11;                   // m
  bool noise = true;
  bool smoothing = true;
  // Neighbours whose depth differs from the centre pixel by more than this share of its depth
  // are left out of the average, so that smoothing does not bridge depth discontinuities.
  double smoothing_max_rel_jump = 0.05;
  int threads = 0;  // 0 = the cores this process may run on

  // sigma(z) of the stereo model (m).
  double sigma(double z) const { return e_d * z * z / (fx * baseline); }
};

DepthCameraConfig depthCameraConfig(const protocol::Scenario& scenario);

struct DepthImage {
  int width = 0, height = 0;
  std::vector<float> depth;  // m, row-major, 0 = no return, kTooNearDepth = too near
  float at(int u, int v) const { return depth[static_cast<std::size_t>(v) * width + u]; }
};

class DepthCamera {
 public:
  explicit DepthCamera(DepthCameraConfig config);

  const DepthCameraConfig& config() const { return config_; }
  // Ray through pixel (u, v) in the optical frame, scaled so its z component is 1.
  Eigen::Vector3f pixelRay_C(double u, double v) const;

  // Renders the scene seen from T_W_C. `seed` fixes the noise: the same seed gives the same
  // image whatever the thread count.
  DepthImage render(const RaycastScene& scene, const Eigen::Isometry3d& T_W_C,
                    std::uint64_t seed = 0) const;
  // Exact depth only (no noise, no smoothing): ground truth for tests and evaluation.
  DepthImage renderExact(const RaycastScene& scene, const Eigen::Isometry3d& T_W_C) const;

 private:
  DepthImage cast(const RaycastScene& scene, const Eigen::Isometry3d& T_W_C) const;
  DepthCameraConfig config_;
};

// Rounds to millimetres (0 stays 0; clamped to 65535): the DepthFrame wire encoding.
std::vector<std::uint16_t> toMillimetres(const DepthImage& image);

// Adds N(0, sigma(z)) to every valid pixel; row r uses its own generator seeded from
// (seed, r), so results do not depend on threading.
void addStereoNoise(DepthImage& image, const DepthCameraConfig& config, std::uint64_t seed);
// 3x3 mean over valid neighbours within the relative jump; invalid pixels stay 0.
void smoothDepth(DepthImage& image, double max_rel_jump, int threads = 1);

}  // namespace gs::sim
