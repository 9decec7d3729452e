#include "gs/mapping/tsdf_integrator.h"

#include "analytic_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace gs::mapping {
namespace {

using testing::AnalyticScene;
using testing::RenderedFrame;

TsdfLayer::Config layerConfig(double voxel) {
  TsdfLayer::Config c;
  c.voxel_size = voxel;
  return c;
}

AnalyticScene wallScene() {
  AnalyticScene s;
  s.planes.push_back({Eigen::Vector3d(-1, 0, 0), -5.0});  // wall x = 5, free side x < 5
  return s;
}

// Every behaviour below holds for both ways of integrating: casting rays (the default) and
// projecting the frustum's voxels into the image.
class IntegratorModes : public ::testing::TestWithParam<bool> {
 protected:
  static TsdfIntegrator::Config modeConfig() {
    TsdfIntegrator::Config c;
    c.projective = GetParam();
    return c;
  }
};

INSTANTIATE_TEST_SUITE_P(Integration, IntegratorModes, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return i.param ? std::string("Projective") : std::string("RayCast");
                         });

TEST_P(IntegratorModes, FrontalWallDistancesMatchAnalyticWithinBand) {
  TsdfLayer layer(layerConfig(0.1));
  TsdfIntegrator integrator(&layer, modeConfig());
  const AnalyticScene scene = wallScene();
  const auto k = testing::defaultIntrinsics(160, 120, 200, 0.2, 8.0);
  RenderedFrame f;
  testing::render(scene, testing::lookAt({0, 0, 0}, {1, 0, 0}), k, 160, 120, &f);
  const IntegrationResult r = integrator.integrate(f.frame);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_GT(r.changed_blocks.size(), 10u);
  EXPECT_EQ(r.stats.surface_pixels, 160u * 120u);
  if (!GetParam()) {
    EXPECT_GT(r.stats.rays, 0u);
    EXPECT_LT(r.stats.rays, r.stats.surface_pixels);  // bundling merged pixels
  }
  // A second frame: at 5 m with f = 200 px and 0.1 m voxels one frame's weight is ~W_th (0.29
  // expected); ray casting scatters it around that (a ray near a voxel's centre gives it
  // more), projection gives every voxel the expectation, just below W_th.
  ASSERT_TRUE(integrator.integrate(f.frame).ok());

  double sum_sq = 0.0;
  int n = 0;
  layer.forEachBlock([&](const BlockIndex& b, const TsdfBlock& block) {
    for (int z = 0; z < kBlockSide; ++z)
      for (int y = 0; y < kBlockSide; ++y)
        for (int x = 0; x < kBlockSide; ++x) {
          const TsdfVoxel& v = block.at(x, y, z);
          if (!layer.isKnown(v)) continue;
          const double sdf =
              scene.signedDistance(layer.voxelCenter(TsdfLayer::globalOf(b, x, y, z)));
          if (std::abs(sdf) > 2 * layer.voxelSize()) continue;
          sum_sq += (v.distance - sdf) * (v.distance - sdf);
          ++n;
        }
  });
  ASSERT_GT(n, 100);
  EXPECT_LT(std::sqrt(sum_sq / n), 0.2 * layer.voxelSize());
}

TEST_P(IntegratorModes, FreeSpaceBeforeSurfaceUnknownBehindAndBeyond) {
  TsdfLayer layer(layerConfig(0.1));
  TsdfIntegrator integrator(&layer, modeConfig());
  const auto k = testing::defaultIntrinsics(160, 120, 200, 0.2, 8.0);
  RenderedFrame f;
  testing::render(wallScene(), testing::lookAt({0, 0, 0}, {1, 0, 0}), k, 160, 120, &f);
  // Twice: free space gains weight as ~1/r^4, and one frame leaves the voxels just before the
  // band near W_th here (ray carving's sum over a few bundled rays lands on either side).
  ASSERT_TRUE(integrator.integrate(f.frame).ok());
  ASSERT_TRUE(integrator.integrate(f.frame).ok());
  for (double x = 0.5; x < 5.0 - layer.truncation() - 0.1; x += 0.1) {
    EXPECT_EQ(layer.state(layer.voxelIndexOf({x, 0.05, 0.05})), VoxelState::kEmpty) << x;
  }
  EXPECT_EQ(layer.state(layer.voxelIndexOf({5.05, 0.05, 0.05})), VoxelState::kOccupied);
  for (double x = 5.0 + layer.truncation() + 0.15; x < 7.0; x += 0.1) {
    EXPECT_EQ(layer.state(layer.voxelIndexOf({x, 0.05, 0.05})), VoxelState::kUnknown) << x;
  }
  EXPECT_EQ(layer.state(layer.voxelIndexOf({-1.0, 0.0, 0.0})), VoxelState::kUnknown);
  EXPECT_EQ(layer.state(layer.voxelIndexOf({2.0, 0.0, 3.0})), VoxelState::kUnknown);  // outside FOV
}

TEST_P(IntegratorModes, ClearingCarvesNoReturnPixelsToMaxRange) {
  const auto k = testing::defaultIntrinsics(80, 60, 100, 0.2, 6.0);
  RenderedFrame f;
  testing::render(AnalyticScene(), testing::lookAt({0, 0, 0}, {1, 0, 0}), k, 80, 60, &f);
  for (bool clearing : {true, false}) {
    TsdfLayer layer(layerConfig(0.2));
    TsdfIntegrator::Config ic = modeConfig();
    ic.clearing = clearing;
    TsdfIntegrator integrator(&layer, ic);
    ASSERT_TRUE(integrator.integrate(f.frame).ok());
    const VoxelState s = layer.state(layer.voxelIndexOf({4.0, 0.1, 0.1}));
    EXPECT_EQ(s, clearing ? VoxelState::kEmpty : VoxelState::kUnknown);
    EXPECT_EQ(layer.state(layer.voxelIndexOf({7.0, 0.1, 0.1})), VoxelState::kUnknown);
  }
}

// A surface nearer than min range is "too near", not "no return": with clearing on, carving
// along those pixels would cut through the very wall the camera could not measure.
TEST_P(IntegratorModes, TooNearReturnsChangeNothingEvenWithClearing) {
  AnalyticScene near_wall;
  near_wall.planes.push_back({Eigen::Vector3d(-1, 0, 0), -1.0});  // wall x = 1
  const auto k = testing::defaultIntrinsics(80, 60, 100, 1.6, 6.0);
  RenderedFrame f;
  testing::render(near_wall, testing::lookAt({0, 0, 0}, {1, 0, 0}), k, 80, 60, &f);
  TsdfLayer layer(layerConfig(0.2));
  TsdfIntegrator::Config ic = modeConfig();
  ic.clearing = true;
  TsdfIntegrator integrator(&layer, ic);
  const std::uint64_t before = layer.checksum();
  ASSERT_TRUE(integrator.integrate(f.frame).ok());
  EXPECT_EQ(layer.checksum(), before);
  EXPECT_EQ(layer.numBlocks(), 0u);
  EXPECT_EQ(layer.state(layer.voxelIndexOf({3.0, 0.1, 0.1})), VoxelState::kUnknown);
  // The same pixels as millimetres below min range (1 mm, the simulator's too-near code).
  std::vector<std::uint16_t> mm(f.depth_m.size(), 1);
  f.frame.depth_m = {};
  f.frame.depth_mm = mm;
  ASSERT_TRUE(integrator.integrate(f.frame).ok());
  EXPECT_EQ(layer.checksum(), before);
}

TEST_P(IntegratorModes, MillimetreAndMetreInputsAgreeOnStates) {
  const auto k = testing::defaultIntrinsics(80, 60, 100, 0.2, 8.0);
  RenderedFrame f;
  testing::render(wallScene(), testing::lookAt({0, 0, 0}, {1, 0, 0}), k, 80, 60, &f);
  std::vector<std::uint16_t> mm(f.depth_m.size());
  for (std::size_t i = 0; i < mm.size(); ++i) {
    mm[i] = static_cast<std::uint16_t>(std::lround(f.depth_m[i] * 1000.0f));
  }
  DepthFrame fm = f.frame;
  fm.depth_m = {};
  fm.depth_mm = mm;
  TsdfLayer a(layerConfig(0.2)), b(layerConfig(0.2));
  ASSERT_TRUE(TsdfIntegrator(&a, modeConfig()).integrate(f.frame).ok());
  ASSERT_TRUE(TsdfIntegrator(&b, modeConfig()).integrate(fm).ok());
  EXPECT_EQ(a.blockIndices(), b.blockIndices());
  for (double x = 0.5; x < 6.0; x += 0.2) {
    const auto v = a.voxelIndexOf({x, 0.1, 0.1});
    EXPECT_EQ(a.state(v), b.state(v)) << x;
  }
}

AnalyticScene mixedScene() {
  AnalyticScene s;
  s.planes.push_back({Eigen::Vector3d(0, 0, 1), 0.0});  // ground
  s.spheres.push_back({Eigen::Vector3d(4, 1, 1), 1.0});
  s.boxes.push_back({Eigen::Vector3d(5, -3, 0), Eigen::Vector3d(7, -1, 3)});
  return s;
}

TEST_P(IntegratorModes, BitIdenticalForOneTwoFourThreads) {
  const auto k = testing::defaultIntrinsics(200, 120, 120, 0.3, 8.0);
  std::vector<Eigen::Isometry3d> poses = {testing::lookAt({0, 0, 1.5}, {5, 0, 1}),
                                          testing::lookAt({1, 3, 2}, {5, -1, 1}),
                                          testing::lookAt({0, -5, 1}, {5, 0, 1})};
  for (bool bundle : {true, false}) {
    std::uint64_t reference = 0;
    for (int threads : {1, 2, 4}) {
      TsdfLayer layer(layerConfig(0.15));
      TsdfIntegrator::Config ic = modeConfig();
      ic.num_threads = threads;
      ic.bundle_rays = bundle;
      ic.projective_thread_grain = 0.0;  // split every stage, however small the frame
      TsdfIntegrator integrator(&layer, ic);
      for (const auto& T : poses) {
        RenderedFrame f;
        testing::render(mixedScene(), T, k, 200, 120, &f);
        ASSERT_TRUE(integrator.integrate(f.frame).ok());
      }
      ASSERT_GT(layer.numBlocks(), 0u);
      if (threads == 1) {
        reference = layer.checksum();
      } else {
        EXPECT_EQ(layer.checksum(), reference) << threads << " threads, bundle " << bundle;
      }
    }
  }
}

TEST(TsdfIntegrator, ProjectiveAndRayCastingAgreeOnVoxelStates) {
  const auto k = testing::defaultIntrinsics(200, 120, 120, 0.3, 8.0);
  std::vector<Eigen::Isometry3d> poses = {testing::lookAt({0, 0, 1.5}, {5, 0, 1}),
                                          testing::lookAt({1, 3, 2}, {5, -1, 1}),
                                          testing::lookAt({0, -5, 1}, {5, 0, 1})};
  TsdfLayer ray(layerConfig(0.15)), proj(layerConfig(0.15));
  TsdfIntegrator::Config pc;
  pc.projective = true;
  TsdfIntegrator ray_integrator(&ray), proj_integrator(&proj, pc);
  for (const auto& T : poses) {
    RenderedFrame f;
    testing::render(mixedScene(), T, k, 200, 120, &f);
    ASSERT_TRUE(ray_integrator.integrate(f.frame).ok());
    ASSERT_TRUE(proj_integrator.integrate(f.frame).ok());
  }
  // Voxels known to both maps have the same state (they may differ at silhouettes, where a
  // voxel's centre and the rays through its corners disagree); about as many voxels are known
  // (far free space is near W_th in one frame, so single voxels flip either way); free-space
  // weights are the rays' sums on average; and neither carves into the objects.
  std::size_t known_ray = 0, known_proj = 0, both = 0, same = 0, carved_solid = 0;
  std::vector<double> ratios;
  proj.forEachBlock([&](const BlockIndex& bi, const TsdfBlock& block) {
    for (int i = 0; i < kVoxelsPerBlock; ++i) {
      const GlobalVoxelIndex g = TsdfLayer::globalOf(
          bi, i % kBlockSide, (i / kBlockSide) % kBlockSide, i / (kBlockSide * kBlockSide));
      const VoxelState sp = proj.state(g), sr = ray.state(g);
      known_proj += sp != VoxelState::kUnknown;
      if (sp != VoxelState::kUnknown && sr != VoxelState::kUnknown) {
        ++both;
        same += sp == sr;
      }
      const TsdfVoxel* r = ray.voxel(g);
      const float tau = static_cast<float>(proj.truncation());
      if (r != nullptr && r->weight > 0.0f && r->distance >= tau && block.voxels[i].distance >= tau)
        ratios.push_back(block.voxels[i].weight / r->weight);
    }
  });
  for (const TsdfLayer* layer : {&ray, &proj}) {
    layer->forEachBlock([&](const BlockIndex& bi, const TsdfBlock&) {
      for (int i = 0; i < kVoxelsPerBlock; ++i) {
        const GlobalVoxelIndex g = TsdfLayer::globalOf(
            bi, i % kBlockSide, (i / kBlockSide) % kBlockSide, i / (kBlockSide * kBlockSide));
        if (layer == &ray) known_ray += layer->state(g) != VoxelState::kUnknown;
        carved_solid += layer->state(g) == VoxelState::kEmpty &&
                        mixedScene().signedDistance(layer->voxelCenter(g)) < -layer->truncation();
      }
    });
  }
  ASSERT_GT(both, 10000u);
  EXPECT_GT(static_cast<double>(same) / both, 0.99) << same << " of " << both;
  EXPECT_NEAR(static_cast<double>(known_proj) / known_ray, 1.0, 0.1);
  ASSERT_FALSE(ratios.empty());
  std::sort(ratios.begin(), ratios.end());
  EXPECT_NEAR(ratios[ratios.size() / 2], 1.0, 0.1);  // median free-space weight, proj / ray
  EXPECT_EQ(carved_solid, 0u);
}

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    k_ = testing::defaultIntrinsics(40, 30, 50, 0.2, 8.0);
    testing::render(wallScene(), testing::lookAt({0, 0, 0}, {1, 0, 0}), k_, 40, 30, &good_);
    ASSERT_TRUE(integrator_.integrate(good_.frame).ok());
    before_ = layer_.checksum();
  }
  void expectRefused(const DepthFrame& f, ErrorCode code, const std::string& word) {
    const IntegrationResult r = integrator_.integrate(f);
    EXPECT_FALSE(r.ok());
    EXPECT_EQ(r.status.code, code) << r.status.message;
    EXPECT_NE(r.status.message.find(word), std::string::npos) << r.status.message;
    EXPECT_TRUE(r.changed_blocks.empty());
    EXPECT_EQ(layer_.checksum(), before_);
  }
  TsdfLayer layer_{layerConfig(0.2)};
  TsdfIntegrator integrator_{&layer_};
  CameraIntrinsics k_;
  RenderedFrame good_;
  std::uint64_t before_ = 0;
};

TEST_F(BadInput, NanPose) {
  DepthFrame f = good_.frame;
  f.T_W_C.translation().x() = std::numeric_limits<double>::quiet_NaN();
  expectRefused(f, ErrorCode::kBadPose, "NaN");
}

TEST_F(BadInput, InfRotation) {
  DepthFrame f = good_.frame;
  f.T_W_C.linear()(0, 1) = std::numeric_limits<double>::infinity();
  expectRefused(f, ErrorCode::kBadPose, "pose");
}

TEST_F(BadInput, NonUnitQuaternion) {
  DepthFrame f = good_.frame;
  const Eigen::Quaterniond q(1.2, 0.1, 0.0, 0.0);  // not normalised
  f.T_W_C.linear() = q.toRotationMatrix();
  expectRefused(f, ErrorCode::kBadPose, "orthonormal");
  Eigen::Isometry3d T;
  const Status s = makePose(Eigen::Vector3d::Zero(), q, &T);
  EXPECT_EQ(s.code, ErrorCode::kBadPose);
  EXPECT_NE(s.message.find("unit"), std::string::npos);
  EXPECT_TRUE(makePose(Eigen::Vector3d::Zero(), q.normalized(), &T).ok());
}

TEST_F(BadInput, ZeroOrNegativeIntrinsics) {
  DepthFrame f = good_.frame;
  f.intrinsics.fx = 0.0;
  expectRefused(f, ErrorCode::kBadIntrinsics, "fx");
  f = good_.frame;
  f.intrinsics.fy = -10.0;
  expectRefused(f, ErrorCode::kBadIntrinsics, "fy");
  f = good_.frame;
  f.intrinsics.max_range = 0.1;  // below min_range
  expectRefused(f, ErrorCode::kBadIntrinsics, "range");
}

TEST_F(BadInput, SizeMismatch) {
  DepthFrame f = good_.frame;
  f.width = 41;
  expectRefused(f, ErrorCode::kSizeMismatch, "width*height");
  f = good_.frame;
  f.depth_m = {};
  expectRefused(f, ErrorCode::kSizeMismatch, "exactly one");
}

TEST_F(BadInput, AbsurdDepth) {
  std::vector<float> d = good_.depth_m;
  d[17] = 1.0e6f;
  DepthFrame f = good_.frame;
  f.depth_m = d;
  expectRefused(f, ErrorCode::kBadDepth, "pixel 17");
  d[17] = -1.0f;
  expectRefused(f, ErrorCode::kBadDepth, "pixel 17");
  d[17] = std::numeric_limits<float>::infinity();
  expectRefused(f, ErrorCode::kBadDepth, "pixel 17");
  std::vector<std::uint16_t> mm(d.size(), 5000);
  mm[3] = 60000;  // 60 m from an 8 m camera
  f.depth_m = {};
  f.depth_mm = mm;
  expectRefused(f, ErrorCode::kBadDepth, "pixel 3");
}

}  // namespace
}  // namespace gs::mapping
