// Frames and a whole-map outcome for the kernel-equivalence tests (test_integrator_pixels,
// test_projective_integration): a building-like scene seen from a ring of random poses on both
// sides of the origin, with every kind of pixel the integrator tells apart.
#pragma once

#include "analytic_scene.h"
#include "gs/mapping/tsdf_integrator.h"
#include "gs/mapping/tsdf_layer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace gs::mapping::testing {

inline AnalyticScene plantLikeScene() {
  AnalyticScene s;
  s.planes.push_back({Eigen::Vector3d(0, 0, 1), 0.0});
  s.boxes.push_back({Eigen::Vector3d(-6, -4, 0), Eigen::Vector3d(6, 4, 9)});
  s.boxes.push_back({Eigen::Vector3d(6, -2, 0), Eigen::Vector3d(9, 2, 5)});
  s.boxes.push_back({Eigen::Vector3d(-10, 6, 0), Eigen::Vector3d(-8, 8, 14)});
  s.spheres.push_back({Eigen::Vector3d(3, 7, 2), 1.5});
  return s;
}

// Frames as gsd receives them: millimetre depth, or metres with the no-return codes a float
// image can hold (0, NaN), plus returns below min range and beyond max range.
struct Frames {
  std::vector<RenderedFrame> rendered;
  std::vector<std::vector<std::uint16_t>> mm;
  std::vector<DepthFrame> frames;
};

inline Frames makeFrames(int w, int h, const CameraIntrinsics& k, bool millimetres, int n,
                         std::uint32_t seed) {
  const AnalyticScene scene = plantLikeScene();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Frames out;
  out.rendered.resize(static_cast<std::size_t>(n));
  out.mm.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * (i + unit(rng)) / n;
    // Eyes on both sides of the origin: negative and positive world coordinates, which the
    // vector floor and truncation must get right.
    const Eigen::Vector3d eye(11 * std::cos(a), 9 * std::sin(a), 1.0 + 4 * unit(rng));
    const Eigen::Vector3d target(5 * std::cos(a), 3 * std::sin(a), 1.0 + 6 * unit(rng));
    RenderedFrame& r = out.rendered[static_cast<std::size_t>(i)];
    render(scene, lookAt(eye, target), k, w, h, &r);
    for (float& d : r.depth_m) {
      const double p = unit(rng);
      if (p < 0.01) d = std::numeric_limits<float>::quiet_NaN();
      if (p > 0.99) d = static_cast<float>(k.max_range + 1.0);  // beyond range: clears
      if (p > 0.985 && p <= 0.99) d = static_cast<float>(0.5 * k.min_range);
    }
    std::vector<std::uint16_t>& mm = out.mm[static_cast<std::size_t>(i)];
    for (float d : r.depth_m) {
      mm.push_back(std::isfinite(d) ? static_cast<std::uint16_t>(std::lround(d * 1000.0)) : 0);
    }
    DepthFrame f = r.frame;
    f.depth_m = r.depth_m;
    if (millimetres) {
      f.depth_m = {};
      f.depth_mm = mm;
    }
    out.frames.push_back(f);
  }
  return out;
}

struct Outcome {
  std::uint64_t checksum = 0;
  std::size_t blocks = 0, rays = 0, surface = 0, clearing = 0;
  PixelKernel ran = PixelKernel::kAuto;
};

inline Outcome integrateAll(const Frames& frames, TsdfIntegrator::Config ic, PixelKernel kernel) {
  TsdfLayer::Config lc;
  lc.voxel_size = 0.3;
  TsdfLayer layer(lc);
  ic.pixel_kernel = kernel;
  TsdfIntegrator integrator(&layer, ic);
  Outcome o;
  for (const DepthFrame& f : frames.frames) {
    const IntegrationResult r = integrator.integrate(f);
    EXPECT_TRUE(r.ok()) << r.status.message;
    o.rays += r.stats.rays;
    o.surface += r.stats.surface_pixels;
    o.clearing += r.stats.clearing_pixels;
    o.ran = r.stats.pixel_kernel;
  }
  o.checksum = layer.checksum();
  o.blocks = layer.numBlocks();
  return o;
}

inline void expectSame(const Outcome& a, const Outcome& b, const std::string& what) {
  EXPECT_EQ(a.checksum, b.checksum) << what;
  EXPECT_EQ(a.blocks, b.blocks) << what;
  EXPECT_EQ(a.rays, b.rays) << what;
  EXPECT_EQ(a.surface, b.surface) << what;
  EXPECT_EQ(a.clearing, b.clearing) << what;
}

}  // namespace gs::mapping::testing
