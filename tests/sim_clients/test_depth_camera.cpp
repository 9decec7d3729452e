// Depth camera vs analytic geometry: exact depth without noise, FOV edges, range limits,
// the stereo noise model's sigma(z), and smoothing that never fills holes.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gs/sim/depth_camera.h"
#include "gs/sim/frames.h"
#include "gs/sim/mesh_primitives.h"

using Eigen::Vector3f;
using gs::sim::DepthCamera;
using gs::sim::DepthCameraConfig;
using gs::sim::RaycastScene;
using gs::sim::UavPose;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

DepthCameraConfig exactConfig() {
  DepthCameraConfig c;
  c.noise = false;
  c.smoothing = false;
  c.threads = 2;
  return c;
}

// Vertical wall x = x0 facing the camera, 200 x 200 m.
gs::sim::TriangleMesh wall(float x0) {
  return gs::sim::makeBox({x0, -100, -100}, {x0 + 1, 100, 100});
}

RaycastScene build(const gs::sim::TriangleMesh& m) {
  auto s = RaycastScene::build(m);
  EXPECT_TRUE(s);
  return std::move(s).value();
}

}  // namespace

TEST(Frames, OpticalAxesFollowYaw) {
  UavPose pose;
  pose.position = {1, 2, 3};
  pose.yaw = 90 * kDeg;
  const Eigen::Isometry3d T = gs::sim::T_W_C(pose);
  EXPECT_TRUE(T.linear().col(2).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));   // z_C: forward
  EXPECT_TRUE(T.linear().col(0).isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));   // x_C: right
  EXPECT_TRUE(T.linear().col(1).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));  // y_C: down
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(DepthCamera, PlaneDepthExactWithNoiseOff) {
  const RaycastScene scene = build(wall(5.f));
  const DepthCamera cam(exactConfig());
  UavPose pose;
  pose.position = {0, 0, 1};
  pose.yaw = 25 * kDeg;
  const auto T = gs::sim::T_W_C(pose);
  const auto img = cam.render(scene, T, 1);
  int checked = 0;
  for (int v = 0; v < img.height; v += 7) {
    for (int u = 0; u < img.width; u += 7) {
      const Eigen::Vector3d d_W = T.linear() * cam.pixelRay_C(u, v).cast<double>();
      const double t = (5.0 - T.translation().x()) / d_W.x();  // depth: d has z_C = 1
      if (t < 1.6 || t > 8.0) {
        EXPECT_EQ(img.at(u, v), 0.f);
        continue;
      }
      ASSERT_NEAR(img.at(u, v), t, 1e-3) << u << "," << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
  const auto mm = gs::sim::toMillimetres(img);
  EXPECT_EQ(mm[img.height / 2 * img.width + img.width / 2],
            static_cast<std::uint16_t>(std::lround(img.at(img.width / 2, img.height / 2) * 1000)));
}

TEST(DepthCamera, SphereDepthExactWithNoiseOff) {
  const Vector3f c(4, 0.5f, -0.3f);
  const float R = 1.2f;
  const RaycastScene scene = build(gs::sim::makeEllipsoid(c, Vector3f::Constant(R), 96, 192));
  const DepthCamera cam(exactConfig());
  const Eigen::Isometry3d T = gs::sim::T_W_C(UavPose{});
  const auto img = cam.render(scene, T);
  int checked = 0;
  for (int v = 0; v < img.height; ++v) {
    for (int u = 0; u < img.width; ++u) {
      const Eigen::Vector3d d = (T.linear() * cam.pixelRay_C(u, v).cast<double>());
      const Eigen::Vector3d oc = -c.cast<double>();
      // |t d + oc|^2 = R^2
      const double a = d.squaredNorm(), b = 2 * d.dot(oc), cc = oc.squaredNorm() - R * R;
      const double disc = b * b - 4 * a * cc;
      if (disc < 0) {
        EXPECT_EQ(img.at(u, v), 0.f);
        continue;
      }
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      const Eigen::Vector3d n = (t * d + oc).normalized();
      // Away from the silhouette, where the tessellation error is below 1 mm.
      if (-n.dot(d.normalized()) < 0.5) continue;
      ASSERT_NEAR(img.at(u, v), t, 1e-3) << u << "," << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 2000);
}

TEST(DepthCamera, FovEdges) {
  // Thin poles at 40 deg (inside the 45 deg half FOV) and 46 deg (outside) to the left.
  gs::sim::TriangleMesh m;
  for (double deg : {40.0, 46.0}) {
    const float y = static_cast<float>(5 * std::tan(deg * kDeg));
    m.append(gs::sim::makeBox({4.95f, y - 0.02f, -3}, {5.05f, y + 0.02f, 3}));
  }
  // Thin bars at 28 deg (inside the 30 deg half FOV) and 32 deg (outside) above.
  for (double deg : {28.0, 32.0}) {
    const float z = static_cast<float>(5 * std::tan(deg * kDeg));
    m.append(gs::sim::makeBox({4.95f, -0.5f, z - 0.02f}, {5.05f, 0.5f, z + 0.02f}));
  }
  const RaycastScene scene = build(m);
  const DepthCamera cam(exactConfig());
  const auto img = cam.render(scene, gs::sim::T_W_C(UavPose{}));
  const auto& cfg = cam.config();
  double sum_u = 0;
  int n_pole = 0;
  for (int v = 0; v < img.height; ++v) {
    for (int u = 0; u < 100; ++u) {
      if (img.at(u, v) > 0) {
        sum_u += u;
        ++n_pole;
      }
    }
  }
  ASSERT_GT(n_pole, 0) << "pole inside the FOV not seen";
  // y = +left maps to x_C = -y, so u = cx - fx tan(40 deg).
  EXPECT_NEAR(sum_u / n_pole, cfg.cx - cfg.fx * std::tan(40 * kDeg), 1.0);
  double sum_v = 0;
  int n_bar = 0;
  for (int v = 0; v < img.height; ++v) {
    for (int u = 300; u < 450; ++u) {
      if (img.at(u, v) > 0) {
        sum_v += v;
        ++n_bar;
      }
    }
  }
  ASSERT_GT(n_bar, 0);
  EXPECT_NEAR(sum_v / n_bar, cfg.cy - cfg.fy * std::tan(28 * kDeg), 1.0);
  // Nothing else: the 46 deg pole and 32 deg bar are outside the image.
  int others = 0;
  for (int v = 0; v < img.height; ++v) {
    for (int u = 0; u < img.width; ++u) {
      if (img.at(u, v) > 0 && u >= 100 && !(u >= 300 && u < 450)) ++others;
    }
  }
  EXPECT_EQ(others, 0);
}

TEST(DepthCamera, RangeLimits) {
  const DepthCamera cam(exactConfig());
  const auto T = gs::sim::T_W_C(UavPose{});
  const float min_range = static_cast<float>(cam.config().min_range);
  auto countValid = [&](const gs::sim::DepthImage& img) {
    int n = 0;
    for (float d : img.depth) n += d >= min_range;
    return n;
  };
  auto countTooNear = [](const gs::sim::DepthImage& img) {
    int n = 0;
    for (float d : img.depth) n += d == gs::sim::kTooNearDepth;
    return n;
  };
  const auto beyond = cam.render(build(wall(8.3f)), T);
  EXPECT_EQ(countValid(beyond), 0);  // beyond max range: no return, 0
  EXPECT_EQ(countTooNear(beyond), 0);
  const int total = cam.config().width * cam.config().height;
  // The centre column sees 7.9 m; off-axis pixels see the same depth (z, not range).
  EXPECT_EQ(countValid(cam.render(build(wall(7.9f)), T)), total);
  // Something closer than min range is reported as too near (never as "no return", which
  // would let the station carve through it), and it hides the wall behind it.
  gs::sim::TriangleMesh near_and_far = wall(5.f);
  near_and_far.append(wall(1.2f));
  EXPECT_EQ(countValid(cam.render(build(near_and_far), T)), 0);
  EXPECT_EQ(countTooNear(cam.render(build(near_and_far), T)), total);
  // With noise and smoothing on, too-near pixels stay exactly too near.
  DepthCameraConfig noisy = exactConfig();
  noisy.noise = noisy.smoothing = true;
  EXPECT_EQ(countTooNear(DepthCamera(noisy).render(build(near_and_far), T, 7)), total);
}

TEST(DepthCamera, NoiseStdMatchesStereoModel) {
  DepthCameraConfig cfg = exactConfig();
  cfg.noise = true;
  const DepthCamera cam(cfg);
  for (float z : {2.f, 4.f, 6.f, 7.5f}) {
    const auto img = cam.render(build(wall(z)), gs::sim::T_W_C(UavPose{}), 42);
    double sum = 0, sum2 = 0;
    int n = 0;
    for (float d : img.depth) {
      if (d <= 0) continue;
      sum += d - z;
      sum2 += (d - z) * (d - z);
      ++n;
    }
    ASSERT_GT(n, 100000);
    const double mean = sum / n;
    const double std = std::sqrt(sum2 / n - mean * mean);
    EXPECT_NEAR(std, cfg.sigma(z), 0.1 * cfg.sigma(z)) << "z = " << z;
    EXPECT_NEAR(mean, 0.0, 0.05 * cfg.sigma(z));
  }
}

TEST(DepthCamera, NoiseIsSeededAndThreadIndependent) {
  const RaycastScene scene = build(wall(4.f));
  DepthCameraConfig cfg;
  cfg.threads = 1;
  const auto a = DepthCamera(cfg).render(scene, gs::sim::T_W_C(UavPose{}), 7);
  cfg.threads = 2;
  const auto b = DepthCamera(cfg).render(scene, gs::sim::T_W_C(UavPose{}), 7);
  const auto c = DepthCamera(cfg).render(scene, gs::sim::T_W_C(UavPose{}), 8);
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_NE(a.depth, c.depth);
}

TEST(DepthSmoothing, NeverFillsHolesAndReducesNoise) {
  gs::sim::DepthImage img;
  img.width = 64;
  img.height = 48;
  img.depth.assign(64 * 48, 3.f);
  DepthCameraConfig cfg;
  gs::sim::addStereoNoise(img, cfg, 5);
  // Holes: a checker of single pixels, a rectangle, the border column.
  for (int v = 0; v < img.height; ++v) {
    for (int u = 0; u < img.width; ++u) {
      if ((u % 5 == 0 && v % 3 == 0) || (u > 40 && u < 50 && v > 10 && v < 30) || u == 0) {
        img.depth[v * img.width + u] = 0.f;
      }
    }
  }
  // A far patch next to the near surface: smoothing must not blend across the jump.
  for (int v = 35; v < 45; ++v) {
    for (int u = 10; u < 20; ++u) img.depth[v * img.width + u] = 6.f;
  }
  const auto before = img;
  gs::sim::smoothDepth(img, cfg.smoothing_max_rel_jump);
  double var_before = 0, var_after = 0;
  int n = 0;
  for (std::size_t i = 0; i < img.depth.size(); ++i) {
    ASSERT_EQ(before.depth[i] == 0.f, img.depth[i] == 0.f) << i;
    if (before.depth[i] > 0.f && before.depth[i] < 5.f) {
      ASSERT_LT(img.depth[i], 3.5f) << "near pixel pulled toward the far patch";
      var_before += (before.depth[i] - 3) * (before.depth[i] - 3);
      var_after += (img.depth[i] - 3) * (img.depth[i] - 3);
      ++n;
    }
    if (before.depth[i] == 6.f) {
      ASSERT_FLOAT_EQ(img.depth[i], 6.f);
    }
  }
  EXPECT_LT(var_after, 0.3 * var_before);
}
