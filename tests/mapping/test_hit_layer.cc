// Hit evidence keeps surfaces thinner than a voxel, seen from both sides, as obstacles (issue
// 20): a 5 cm plate and a 10 cm post under stereo noise, at the paper's two voxel sizes.
#include "gs/mapping/hit_layer.h"
#include "gs/mapping/mapper.h"

#include "analytic_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace gs::mapping {
namespace {

using testing::AnalyticScene;
using testing::Box;
using testing::Plane;
using testing::RenderedFrame;

constexpr int kWidth = 376, kHeight = 217;  // half the sim's 752×434, same 90°×60° FOV
constexpr double kFocal = 188.0;

// The plate spans x in [-0.025, 0.025], the post x, y in [-0.05, 0.05] around (0, 6).
AnalyticScene thinScene() {
  AnalyticScene s;
  s.planes.push_back({Eigen::Vector3d::UnitZ(), 0.0});
  s.boxes.push_back({Eigen::Vector3d(-0.025, -1.5, 0.0), Eigen::Vector3d(0.025, 1.5, 3.0)});
  s.boxes.push_back({Eigen::Vector3d(-0.05, 5.95, 0.0), Eigen::Vector3d(0.05, 6.05, 3.0)});
  return s;
}

// Stereo noise as the simulator's camera has it (sigma = e_d·z²/(f·B), e_d 0.1 px, f 376 px,
// B 0.11 m), then a 3×3 mean over the valid neighbours. The simulator leaves out neighbours
// more than 5 % deeper or nearer; `bridge_edges` averages across depth edges too, a harsher
// filter that leaves stray returns in free space.
void addStereoNoise(std::vector<float>* depth, std::mt19937_64* rng, bool bridge_edges) {
  std::normal_distribution<double> n01(0.0, 1.0);
  for (float& z : *depth) {
    if (z > 0.0f) z = static_cast<float>(z + 0.1 * z * z / (376.0 * 0.11) * n01(*rng));
  }
  const std::vector<float> in = *depth;
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u) {
      if (!(in[static_cast<std::size_t>(v * kWidth + u)] > 0.0f)) continue;
      double sum = 0.0;
      int n = 0;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= kWidth || vv >= kHeight) continue;
          const float z = in[static_cast<std::size_t>(vv * kWidth + uu)];
          const float c = in[static_cast<std::size_t>(v * kWidth + u)];
          if (z > 0.0f && (bridge_edges || std::abs(z - c) <= 0.05f * c)) {
            sum += z;
            ++n;
          }
        }
      (*depth)[static_cast<std::size_t>(v * kWidth + u)] = static_cast<float>(sum / n);
    }
}

Mapper::Config mapperConfig(double voxel, bool hit_obstacles, int threads = 1) {
  Mapper::Config c;
  c.layer.voxel_size = voxel;
  c.layer.bounds.min = Eigen::Vector3d(-12, -8, 0);
  c.layer.bounds.max = Eigen::Vector3d(12, 14, 8);
  c.integrator.max_ray_length = 8.0;  // as gsd sets it
  c.integrator.num_threads = threads;
  c.collision.max_distance = 1.0 + 2.0 * voxel + 0.5;
  c.surface_collision = true;  // obstacles without unknown space: the sharper test
  c.hit_obstacles = hit_obstacles;
  c.hits.miss_margin_per_z2 = 3.0 * 0.1 / (376.0 * 0.11);  // as gsd sets it for this noise
  c.update_mesh = false;
  return c;
}

// Views of both sides of the plate and the post, 3 m and 5 m away, two heights.
void mapBothSides(Mapper* mapper, std::uint64_t seed, bool bridge_edges = false) {
  const AnalyticScene scene = thinScene();
  const CameraIntrinsics k = testing::defaultIntrinsics(kWidth, kHeight, kFocal, 0.5, 8.0);
  std::mt19937_64 rng(seed);
  for (double side : {-1.0, 1.0})
    for (double dist : {3.0, 5.0})
      for (double y : {-1.0, 0.0, 1.0, 5.5, 6.5})
        for (double z : {1.2, 2.4}) {
          RenderedFrame f;
          const Eigen::Vector3d eye(side * dist, y + 0.3 * side, z);
          testing::render(scene, testing::lookAt(eye, Eigen::Vector3d(0.0, y, 1.5)), k, kWidth,
                          kHeight, &f);
          addStereoNoise(&f.depth_m, &rng, bridge_edges);
          f.frame.depth_m = f.depth_m;
          ASSERT_TRUE(mapper->integrate(f.frame).ok());
        }
}

// Crossing segments through the observed middle of the plate (along x) and of the post (along
// x and y), at heights the views covered; returns how many are free of `radius`.
int freeCrossings(const CollisionMap& map, double radius) {
  int free = 0;
  for (double z = 0.9; z <= 2.61; z += 0.1) {
    for (double y = -1.0; y <= 1.01; y += 0.1)
      free += map.isSegmentFree({-1.5, y, z}, {1.5, y, z}, radius) ? 1 : 0;
    for (double o : {-0.04, 0.0, 0.04}) {  // through the post
      free += map.isSegmentFree({-1.5, 6.0 + o, z}, {1.5, 6.0 + o, z}, radius) ? 1 : 0;
      free += map.isSegmentFree({o, 4.5, z}, {o, 7.5, z}, radius) ? 1 : 0;
    }
  }
  return free;
}

class ThinSurfaces : public ::testing::TestWithParam<double> {};

TEST_P(ThinSurfaces, PlateAndPostBlockEveryCrossing) {
  const double voxel = GetParam();
  Mapper with_hits(mapperConfig(voxel, true));
  mapBothSides(&with_hits, 7);
  ASSERT_NE(with_hits.surfaceCollision(), nullptr);
  EXPECT_EQ(freeCrossings(*with_hits.surfaceCollision(), 0.05), 0);
  EXPECT_EQ(freeCrossings(with_hits.collision(), 0.05), 0);
  // A UAV of radius 1 m cannot be placed where its sphere would touch the plate or the post.
  EXPECT_FALSE(with_hits.surfaceCollision()->isSphereFree({0.8, 0.0, 1.8}, 1.0));
  EXPECT_FALSE(with_hits.surfaceCollision()->isSphereFree({-0.8, 6.0, 1.8}, 1.0));
  // ... while 1.6 m from them, outside the noise, it can.
  EXPECT_TRUE(with_hits.surfaceCollision()->isSphereFree({1.6 + voxel, 0.0, 1.8}, 1.0));
  EXPECT_TRUE(with_hits.surfaceCollision()->isSphereFree({-1.6 - voxel, 6.0, 1.8}, 1.0));
}

// The failure the hit evidence fixes: from the TSDF alone, the views of both sides average the
// plate's voxels to positive distances and some crossings look free.
TEST(ThinSurfacesTsdfOnly, PlateVanishesAtCoarseVoxels) {
  Mapper tsdf_only(mapperConfig(0.3, false));
  mapBothSides(&tsdf_only, 7);
  EXPECT_GT(freeCrossings(*tsdf_only.surfaceCollision(), 0.05), 0);
}

// Stray returns (noise, smoothed depth edges) are seen through by later frames and cleared:
// hardly any obstacle voxel lies far from every true surface.
TEST_P(ThinSurfaces, StrayReturnsAreCleared) {
  const double voxel = GetParam();
  Mapper mapper(mapperConfig(voxel, true));
  mapBothSides(&mapper, 11, /*bridge_edges=*/true);
  const AnalyticScene scene = thinScene();
  const HitLayer& hits = mapper.hits();
  std::size_t obstacles = 0, far = 0;
  // Noise at 8 m is 0.15 m (1 sigma): 3 sigma of noise, 3 sigma of margin, and the miss
  // margin and a voxel.
  const double far_m = 2 * 0.46 + (hits.config().miss_margin_voxels + 1.0) * voxel;
  for (const BlockIndex& b : hits.blockIndices()) {
    const HitBlock* blk = hits.block(b);
    for (int z = 0; z < kBlockSide; ++z)
      for (int y = 0; y < kBlockSide; ++y)
        for (int x = 0; x < kBlockSide; ++x) {
          if (!hits.isObstacle(blk->voxels[TsdfBlock::linearIndex(x, y, z)])) continue;
          ++obstacles;
          const Eigen::Vector3d c = mapper.layer().voxelCenter(TsdfLayer::globalOf(b, x, y, z));
          far += scene.signedDistance(c) > far_m ? 1 : 0;
        }
  }
  ASSERT_GT(obstacles, 100u);
  EXPECT_LE(far, obstacles / 200) << far << " of " << obstacles << " obstacle voxels are stray";
}

TEST_P(ThinSurfaces, SameResultForAnyThreadCount) {
  const double voxel = GetParam();
  Mapper one(mapperConfig(voxel, true, 1)), two(mapperConfig(voxel, true, 2));
  mapBothSides(&one, 3);
  mapBothSides(&two, 3);
  ASSERT_EQ(one.hits().blockIndices(), two.hits().blockIndices());
  for (const BlockIndex& b : one.hits().blockIndices())
    for (int i = 0; i < kVoxelsPerBlock; ++i) {
      const HitVoxel& a = one.hits().block(b)->voxels[static_cast<std::size_t>(i)];
      const HitVoxel& c = two.hits().block(b)->voxels[static_cast<std::size_t>(i)];
      ASSERT_EQ(a.hits, c.hits);
      ASSERT_EQ(a.misses, c.misses);
    }
}

// The collision maps updated frame by frame equal ones computed from scratch on the final
// layers: incremental updates miss no block the hit evidence changed.
TEST_P(ThinSurfaces, IncrementalCollisionEqualsRecompute) {
  const double voxel = GetParam();
  Mapper mapper(mapperConfig(voxel, true));
  mapBothSides(&mapper, 5);
  const Mapper::Config c = mapperConfig(voxel, true);
  CollisionMap full(&mapper.layer(), c.collision, &mapper.hits());
  full.recomputeAll();
  CollisionMap::Config optimistic = c.collision;
  optimistic.unknown_is_obstacle = false;
  CollisionMap full_surface(&mapper.layer(), optimistic, &mapper.hits());
  full_surface.recomputeAll();
  std::size_t compared = 0;
  for (double z = 0.15; z < 4.0; z += voxel)
    for (double y = -3.0; y < 8.0; y += voxel)
      for (double x = -6.0; x < 6.0; x += voxel) {
        const Eigen::Vector3d p(x, y, z);
        ASSERT_EQ(mapper.collision().distance(p), full.distance(p)) << p.transpose();
        ASSERT_EQ(mapper.surfaceCollision()->distance(p), full_surface.distance(p))
            << p.transpose();
        ++compared;
      }
  EXPECT_GT(compared, 10000u);
}

INSTANTIATE_TEST_SUITE_P(PaperVoxelSizes, ThinSurfaces, ::testing::Values(0.3, 0.15),
                         [](const auto& info) { return info.param > 0.2 ? "r0_30" : "r0_15"; });

// Votes count frames: one frame's return makes an obstacle, frames that see through the voxel
// clear it once they outnumber the hits clear_ratio to one.
TEST(HitLayerVotes, ClearedOnlyByRepeatedSeeThrough) {
  TsdfLayer::Config lc;
  lc.voxel_size = 0.2;
  TsdfLayer layer(lc);
  HitLayer hits(&layer);
  const CameraIntrinsics k = testing::defaultIntrinsics(64, 48, 32.0, 0.5, 8.0);
  auto frame = [&](float z, std::vector<float>* buf) {
    buf->assign(64 * 48, z);
    DepthFrame f;
    f.width = 64;
    f.height = 48;
    f.depth_m = *buf;
    f.intrinsics = k;
    return f;  // camera at the origin looking along +z
  };
  std::vector<float> near_buf, far_buf;
  const DepthFrame near_wall = frame(3.0f, &near_buf), far_wall = frame(6.0f, &far_buf);
  const std::vector<BlockIndex> all = {TsdfLayer::blockOf(layer.voxelIndexOf({0, 0, 3.01}))};
  const GlobalVoxelIndex target = layer.voxelIndexOf({0.0, 0.0, 3.01});
  auto flips = [&](const DepthFrame& f) {
    const std::vector<BlockIndex> flipped = hits.integrate(f, all);
    return std::find(flipped.begin(), flipped.end(), all[0]) != flipped.end();
  };
  EXPECT_TRUE(flips(near_wall));
  EXPECT_TRUE(hits.isObstacle(target));
  const int needed = static_cast<int>(std::ceil(hits.config().clear_ratio));
  for (int i = 0; i < needed - 1; ++i) {
    hits.integrate(far_wall, all);
    EXPECT_TRUE(hits.isObstacle(target)) << "after " << i + 1 << " see-through frames";
  }
  EXPECT_TRUE(flips(far_wall));
  EXPECT_FALSE(hits.isObstacle(target));
  // Seen again: an obstacle again, and it takes more see-through frames to clear it now.
  hits.integrate(near_wall, all);
  hits.integrate(near_wall, all);
  EXPECT_TRUE(hits.isObstacle(target));
}

}  // namespace
}  // namespace gs::mapping
