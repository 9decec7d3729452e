#include "gs/sim/depth_camera.h"

#include "threads.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>

namespace gs::sim {
namespace {

constexpr int kTile = 4;  // 4 x 4 pixel tiles = one 16-ray packet

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

int threadCount(int requested, int rows) {
  const int n = requested > 0 ? requested : detail::usableCores();
  return std::clamp(n, 1, std::max(1, rows / kTile));
}

// Runs body(first_row, last_row) over bands of kTile rows handed out round-robin.
template <typename F>
void parallelRows(int rows, int threads, F&& body) {
  const int bands = (rows + kTile - 1) / kTile;
  auto worker = [&](int t) {
    for (int b = t; b < bands; b += threads) body(b * kTile, std::min(rows, (b + 1) * kTile));
  };
  if (threads <= 1) {
    worker(0);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (auto& th : pool) th.join();
}

}  // namespace

DepthCameraConfig depthCameraConfig(const protocol::Scenario& s) {
  DepthCameraConfig c;
  c.width = s.camera.width;
  c.height = s.camera.height;
  c.fx = s.camera.fx;
  c.fy = s.camera.fy;
  c.cx = s.cxOrCentre();
  c.cy = s.cyOrCentre();
  c.min_range = s.camera.min_range;
  c.max_range = s.camera.max_range;
  c.e_d = s.camera.e_d;
  c.baseline = s.camera.baseline;
  c.noise = s.camera.noise;
  c.smoothing = s.camera.smoothing;
  return c;
}

DepthCamera::DepthCamera(DepthCameraConfig config) : config_(config) {}

Eigen::Vector3f DepthCamera::pixelRay_C(double u, double v) const {
  return Eigen::Vector3f(static_cast<float>((u - config_.cx) / config_.fx),
                         static_cast<float>((v - config_.cy) / config_.fy), 1.f);
}

DepthImage DepthCamera::cast(const RaycastScene& scene, const Eigen::Isometry3d& T_W_C) const {
  const int W = config_.width, H = config_.height;
  DepthImage img;
  img.width = W;
  img.height = H;
  img.depth.assign(static_cast<std::size_t>(W) * H, 0.f);
  if (W <= 0 || H <= 0) return img;
  const Eigen::Matrix3f R_W_C = T_W_C.linear().cast<float>();
  const Eigen::Vector3f origin_W = T_W_C.translation().cast<float>();
  const float min_z = static_cast<float>(config_.min_range);
  const float max_z = static_cast<float>(config_.max_range);

  parallelRows(H, threadCount(config_.threads, H), [&](int r0, int r1) {
    // Rays of this band in tile order so each packet of 16 is a compact 4 x 4 patch.
    std::vector<Ray> rays;
    std::vector<int> pixel;
    rays.reserve(static_cast<std::size_t>(W) * kTile);
    pixel.reserve(rays.capacity());
    for (int u0 = 0; u0 < W; u0 += kTile) {
      for (int v = r0; v < r1; ++v) {
        for (int u = u0; u < std::min(W, u0 + kTile); ++u) {
          Ray ray;
          ray.origin = origin_W;
          ray.direction = R_W_C * pixelRay_C(u, v);
          ray.t_far = max_z;
          rays.push_back(ray);
          pixel.push_back(v * W + u);
        }
      }
    }
    std::vector<RayHit> hits(rays.size());
    scene.intersect(rays, hits, true);
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const float z = hits[i].t;  // the ray's z_C component is 1, so t is depth
      if (hits[i].hit() && z >= min_z && z <= max_z) img.depth[pixel[i]] = z;
    }
  });
  return img;
}

DepthImage DepthCamera::renderExact(const RaycastScene& scene,
                                    const Eigen::Isometry3d& T_W_C) const {
  return cast(scene, T_W_C);
}

DepthImage DepthCamera::render(const RaycastScene& scene, const Eigen::Isometry3d& T_W_C,
                               std::uint64_t seed) const {
  DepthImage img = cast(scene, T_W_C);
  if (config_.noise) addStereoNoise(img, config_, seed);
  if (config_.smoothing) {
    smoothDepth(img, config_.smoothing_max_rel_jump, threadCount(config_.threads, img.height));
  }
  return img;
}

void addStereoNoise(DepthImage& image, const DepthCameraConfig& config, std::uint64_t seed) {
  const int H = image.height, W = image.width;
  parallelRows(H, threadCount(config.threads, H), [&](int r0, int r1) {
    for (int v = r0; v < r1; ++v) {
      std::mt19937_64 rng(splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(v))));
      std::normal_distribution<float> normal(0.f, 1.f);
      float* row = image.depth.data() + static_cast<std::size_t>(v) * W;
      for (int u = 0; u < W; ++u) {
        const float z = row[u];
        if (z <= 0.f) continue;
        // Keep a noisy return strictly positive: 0 means "no return" on the wire.
        row[u] = std::max(1e-3f, z + static_cast<float>(config.sigma(z)) * normal(rng));
      }
    }
  });
}

std::vector<std::uint16_t> toMillimetres(const DepthImage& image) {
  std::vector<std::uint16_t> out(image.depth.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const float mm = std::round(image.depth[i] * 1000.f);
    out[i] = image.depth[i] > 0.f ? static_cast<std::uint16_t>(std::clamp(mm, 1.f, 65535.f))
                                  : std::uint16_t{0};
  }
  return out;
}

}  // namespace gs::sim
