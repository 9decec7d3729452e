#include "gs/sim/depth_camera.h"

#include "threads.h"

#include <algorithm>
#include <cmath>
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

// Standard normal samples for the stereo noise. std::normal_distribution over a per-row
// mt19937_64 cost ~11 ms a frame (seeding 312 words per row, two engine calls and a log per
// pair of samples). Here each row's generator is SplitMix64 (state = row key + k·gamma: a
// counter-based stream, so a row's values depend only on (seed, row), never on threading) and
// the Gaussian is Marsaglia & Tsang's ziggurat (2000) with 128 layers: ~99 % of samples cost one
// 64-bit hash, a table look-up and a multiply; the rest take the exact wedge/tail rejection.
class Ziggurat {
 public:
  static const Ziggurat& instance() {
    static const Ziggurat z;
    return z;
  }
  // Next N(0, 1) sample; `next` returns uniform 64-bit words.
  template <typename Next>
  float sample(Next&& next) const {
    for (;;) {
      const std::uint64_t h = next();
      const int layer = static_cast<int>(h & 127u);
      const std::int64_t hz = static_cast<std::int32_t>(h >> 32);  // signed 32-bit abscissa
      const double x = static_cast<double>(hz) * w_[layer];
      if ((hz < 0 ? -hz : hz) < k_[layer]) return static_cast<float>(x);  // inside the box
      if (layer == 0) {  // the tail beyond r: Marsaglia's exponential rejection
        double tx, ty;
        do {
          tx = -std::log(uniform(next())) / kR;
          ty = -std::log(uniform(next()));
        } while (ty + ty < tx * tx);
        return static_cast<float>(hz > 0 ? kR + tx : -kR - tx);
      }
      // The wedge between the box and the density.
      if (f_[layer] + uniform(next()) * (f_[layer - 1] - f_[layer]) < std::exp(-0.5 * x * x)) {
        return static_cast<float>(x);
      }
    }
  }

 private:
  static constexpr double kR = 3.442619855899;       // start of the tail for 128 layers
  static constexpr double kV = 9.91256303526217e-3;  // area of each layer
  static double uniform(std::uint64_t h) {           // (0, 1], never 0 so log() is finite
    return (static_cast<double>(h >> 11) + 1.0) * 0x1.0p-53;
  }
  Ziggurat() {
    const double m = 2147483648.0;  // 2^31: |hz| range
    double dn = kR, tn = kR;
    const double q = kV / std::exp(-0.5 * dn * dn);
    k_[0] = static_cast<std::int64_t>((dn / q) * m);
    k_[1] = 0;
    w_[0] = q / m;
    w_[127] = dn / m;
    f_[0] = 1.0;
    f_[127] = std::exp(-0.5 * dn * dn);
    for (int i = 126; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(kV / dn + std::exp(-0.5 * dn * dn)));
      k_[i + 1] = static_cast<std::int64_t>((dn / tn) * m);
      tn = dn;
      f_[i] = std::exp(-0.5 * dn * dn);
      w_[i] = dn / m;
    }
  }
  std::int64_t k_[128];
  double w_[128], f_[128];
};

// Adds the stereo noise to one row; row v's stream is seeded from (seed, v) only.
void noiseRow(float* row, int width, int v, const DepthCameraConfig& config, std::uint64_t seed) {
  const Ziggurat& zig = Ziggurat::instance();
  std::uint64_t state = splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(v)));
  auto next = [&state] {
    const std::uint64_t h = splitmix64(state);
    state += 0x9E3779B97F4A7C15ull;
    return h;
  };
  for (int u = 0; u < width; ++u) {
    const float z = row[u];
    if (z <= kTooNearDepth) continue;  // no return, or too near: nothing was measured
    // Keep a noisy return strictly positive: 0 means "no return" on the wire.
    row[u] = std::max(kTooNearDepth, z + static_cast<float>(config.sigma(z)) * zig.sample(next));
  }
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

namespace {

// The ray cast of cast(), with the stereo noise applied per band when noise_seed is set.
DepthImage castImpl(const DepthCameraConfig& config, const RaycastScene& scene,
                    const Eigen::Isometry3d& T_W_C, const std::uint64_t* noise_seed) {
  const int W = config.width, H = config.height;
  DepthImage img;
  img.width = W;
  img.height = H;
  img.depth.assign(static_cast<std::size_t>(W) * H, 0.f);
  if (W <= 0 || H <= 0) return img;
  const Eigen::Matrix3f R_W_C = T_W_C.linear().cast<float>();
  const Eigen::Vector3f origin_W = T_W_C.translation().cast<float>();
  const float min_z = static_cast<float>(config.min_range);
  const float max_z = static_cast<float>(config.max_range);

  parallelRows(H, threadCount(config.threads, H), [&](int r0, int r1) {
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
          ray.direction =
              R_W_C * Eigen::Vector3f(static_cast<float>((u - config.cx) / config.fx),
                                      static_cast<float>((v - config.cy) / config.fy), 1.f);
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
      if (!hits[i].hit() || z > max_z) continue;
      img.depth[pixel[i]] = z >= min_z ? z : kTooNearDepth;
    }
    // Noise while the band is hot in cache (rows are keyed by index, so this matches
    // addStereoNoise() on the finished image).
    if (noise_seed != nullptr) {
      for (int v = r0; v < r1; ++v) {
        noiseRow(img.depth.data() + static_cast<std::size_t>(v) * W, W, v, config, *noise_seed);
      }
    }
  });
  return img;
}

}  // namespace

DepthImage DepthCamera::cast(const RaycastScene& scene, const Eigen::Isometry3d& T_W_C) const {
  return castImpl(config_, scene, T_W_C, nullptr);
}

DepthImage DepthCamera::renderExact(const RaycastScene& scene,
                                    const Eigen::Isometry3d& T_W_C) const {
  return cast(scene, T_W_C);
}

DepthImage DepthCamera::render(const RaycastScene& scene, const Eigen::Isometry3d& T_W_C,
                               std::uint64_t seed) const {
  DepthImage img = castImpl(config_, scene, T_W_C, config_.noise ? &seed : nullptr);
  if (config_.smoothing) {
    smoothDepth(img, config_.smoothing_max_rel_jump, threadCount(config_.threads, img.height));
  }
  return img;
}

void addStereoNoise(DepthImage& image, const DepthCameraConfig& config, std::uint64_t seed) {
  const int H = image.height, W = image.width;
  parallelRows(H, threadCount(config.threads, H), [&](int r0, int r1) {
    for (int v = r0; v < r1; ++v) {
      noiseRow(image.depth.data() + static_cast<std::size_t>(v) * W, W, v, config, seed);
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
