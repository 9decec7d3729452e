// Hit evidence cost (timed main, not a pass/fail test): Mapper::integrate per 752×434 frame in
// gsd's configuration (ray-cast integration, max_ray_length = camera range, collision map with
// the unknown-space rule) with map.hit_obstacles on and off, at the paper's two voxel sizes;
// passes alternate so both see the same machine load; medians of 5 passes after a warm-up, and
// the ratio. Then the sphere-query rate on the collision map with hit obstacles (one thread).
// The config mirrors server/src/map_config.cpp for an 8 m camera. Usage: bench_hit_layer
// [passes=5]; each result is also printed as a `BENCH {json}` line for scripts/bench.sh.
#include "analytic_scene.h"
#include "gs/mapping/mapper.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

using namespace gs::mapping;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kW = 752, kH = 434;

// A hall, a thin wall and posts, seen from a ring of poses.
testing::AnalyticScene scene() {
  testing::AnalyticScene s;
  s.planes.push_back({Eigen::Vector3d(0, 0, 1), 0.0});
  s.boxes.push_back({Eigen::Vector3d(-6, -4, 0), Eigen::Vector3d(6, 4, 9)});
  s.boxes.push_back({Eigen::Vector3d(-9, -0.025, 0), Eigen::Vector3d(-7, 0.025, 4)});
  for (int i = 0; i < 6; ++i) {
    const double x = -5 + 2.0 * i;
    s.boxes.push_back({Eigen::Vector3d(x, 5.5, 0), Eigen::Vector3d(x + 0.1, 5.6, 5)});
  }
  return s;
}

std::vector<testing::RenderedFrame> frames(int n) {
  const testing::AnalyticScene sc = scene();
  std::vector<testing::RenderedFrame> out(static_cast<std::size_t>(n));
  const CameraIntrinsics k{376, 376, kW / 2.0, kH / 2.0, 1.6, 8.0};
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const Eigen::Vector3d eye(11 * std::cos(a), 9 * std::sin(a), 2.0 + (i % 3));
    const Eigen::Vector3d target(6 * std::cos(a), 4 * std::sin(a), 3.0);
    testing::render(sc, testing::lookAt(eye, target), k, kW, kH, &out[static_cast<std::size_t>(i)]);
    out[static_cast<std::size_t>(i)].frame.depth_m = out[static_cast<std::size_t>(i)].depth_m;
  }
  return out;
}

Mapper::Config config(double voxel, bool hits) {
  Mapper::Config c;
  c.layer.voxel_size = voxel;
  c.integrator.max_ray_length = 8.0;
  c.collision.max_distance = 1.0 + 2.0 * voxel + 0.5;
  c.hit_obstacles = hits;
  return c;
}

// ms per frame of one pass over `fs` into a fresh mapper.
double pass(const std::vector<testing::RenderedFrame>& fs, double voxel, bool hits) {
  Mapper m(config(voxel, hits));
  const auto t0 = Clock::now();
  for (const auto& f : fs) m.integrate(f.frame);
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return ms / static_cast<double>(fs.size());
}

// ms per frame of HitLayer::integrate alone, beside a TSDF-only mapper.
double hitPass(const std::vector<testing::RenderedFrame>& fs, double voxel) {
  Mapper m(config(voxel, false));
  HitLayer hits(&m.layer());
  double total = 0.0;
  for (const auto& f : fs) {
    const IntegrationResult r = m.integrate(f.frame);
    const auto t0 = Clock::now();
    hits.integrate(f.frame, r.changed_blocks);
    total += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }
  return total / static_cast<double>(fs.size());
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int passes = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const std::vector<testing::RenderedFrame> fs = frames(16);
  std::printf("Mapper::integrate, 16 frames 752x434, ray casting as gsd runs it; median of %d\n",
              passes);
  std::printf("%-8s %14s %14s %8s %14s\n", "voxel", "tsdf only ms", "with hits ms", "ratio",
              "hit pass ms");
  for (double voxel : {0.3, 0.15}) {
    pass(fs, voxel, false);  // warm-up
    pass(fs, voxel, true);
    std::vector<double> off, on, alone;
    for (int r = 0; r < passes; ++r) {
      off.push_back(pass(fs, voxel, false));
      on.push_back(pass(fs, voxel, true));
      alone.push_back(hitPass(fs, voxel));
    }
    std::printf("%-8.2f %14.2f %14.2f %8.2f %14.2f\n", voxel, median(off), median(on),
                median(on) / median(off), median(alone));
    std::printf(
        "BENCH {\"bench\":\"hit_layer\",\"voxel\":%.2f,\"passes\":%d,"
        "\"tsdf_only_ms\":%.4f,\"with_hits_ms\":%.4f,\"hit_pass_ms\":%.4f}\n",
        voxel, passes, median(off), median(on), median(alone));
  }
  Mapper m(config(0.3, true));
  for (const auto& f : fs) m.integrate(f.frame);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> x(-12, 12), y(-10, 10), z(0.5, 8);
  std::vector<Eigen::Vector3d> pts(1 << 20);
  for (auto& p : pts) p = {x(rng), y(rng), z(rng)};
  std::vector<double> rates;
  std::size_t free = 0;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = Clock::now();
    for (const auto& p : pts) free += m.collision().isSphereFree(p, 1.0) ? 1 : 0;
    rates.push_back(pts.size() / std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::printf(
      "isSphereFree (r = 1 m, 0.3 m voxels, hit obstacles): %.1f M queries/s (median of "
      "5, %zu free of %zu)\n",
      median(rates) * 1e-6, free / 5, pts.size());
  std::printf("BENCH {\"bench\":\"hit_layer_queries\",\"voxel\":0.30,\"mqueries_per_s\":%.4f}\n",
              median(rates) * 1e-6);
  std::printf("hit obstacle voxels: %zu in %zu hit blocks\n", m.hits().numObstacleVoxels(),
              m.hits().numBlocks());
  return 0;
}
