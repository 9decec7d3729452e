#include "gs/mapping/mapper.h"

#include "analytic_scene.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace gs::mapping {
namespace {

Mapper::Config config() {
  Mapper::Config c;
  c.layer.voxel_size = 0.2;
  c.layer.bounds.min = Eigen::Vector3d(-10, -10, -0.5);
  c.layer.bounds.max = Eigen::Vector3d(10, 10, 6);
  c.integrator.num_threads = 2;
  return c;
}

testing::AnalyticScene scene() {
  testing::AnalyticScene s;
  s.planes.push_back({Eigen::Vector3d(0, 0, 1), 0.0});
  s.boxes.push_back({Eigen::Vector3d(4, -2, 0), Eigen::Vector3d(7, 2, 3)});
  return s;
}

TEST(Mapper, IntegrateUpdatesEveryDerivedLayer) {
  Mapper mapper(config());
  testing::RenderedFrame f;
  const Eigen::Vector3d eye(0, 0, 1.5);
  testing::render(scene(), testing::lookAt(eye, {5, 0, 1}),
                  testing::defaultIntrinsics(188, 108, 94, 0.5, 8.0), 188, 108, &f);
  const IntegrationResult r = mapper.integrate(f.frame);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_FALSE(r.changed_blocks.empty());
  EXPECT_GT(mapper.ises().size(), 0u);
  EXPECT_GT(mapper.mesh().extract().triangles.size(), 0u);
  EXPECT_GT(mapper.collision().distance(eye + Eigen::Vector3d(1, 0, 0)), 0.5);
  EXPECT_EQ(mapper.collision().distance(Eigen::Vector3d(-5, 0, 1)), 0.0);  // unseen = blocked
  for (const auto& v : mapper.ises().ises()) EXPECT_TRUE(isIse(mapper.layer(), v));

  const std::uint64_t before = mapper.layer().checksum();
  DepthFrame bad = f.frame;
  bad.intrinsics.fx = -1;
  const IntegrationResult refused = mapper.integrate(bad);
  EXPECT_FALSE(refused.ok());
  EXPECT_EQ(mapper.layer().checksum(), before);
}

TEST(Mapper, SurfaceCollisionMapCountsOnlyOccupiedVoxels) {
  EXPECT_EQ(Mapper(config()).surfaceCollision(), nullptr);  // off by default
  Mapper::Config c = config();
  c.surface_collision = true;
  Mapper mapper(c);
  ASSERT_NE(mapper.surfaceCollision(), nullptr);
  testing::RenderedFrame f;
  testing::render(scene(), testing::lookAt({0, 0, 1.5}, {5, 0, 1}),
                  testing::defaultIntrinsics(188, 108, 94, 0.5, 8.0), 188, 108, &f);
  ASSERT_TRUE(mapper.integrate(f.frame).ok());
  const CollisionMap& surface = *mapper.surfaceCollision();
  // Unseen space behind the camera is blocked for the cautious map only; the box's face (x = 4)
  // blocks both.
  const Eigen::Vector3d behind(-5, 0, 1);
  EXPECT_EQ(mapper.collision().distance(behind), 0.0);
  EXPECT_DOUBLE_EQ(surface.distance(behind), c.collision.max_distance);
  EXPECT_LT(surface.distance({3.9, 0, 1}), 0.3);
  EXPECT_LT(mapper.collision().distance({3.9, 0, 1}), 0.3);
  EXPECT_GT(surface.distance({2.5, 0, 1.5}), 1.0);
}

TEST(Mapper, SaveLoadRebuildsDerivedLayers) {
  Mapper mapper(config());
  testing::RenderedFrame f;
  testing::render(scene(), testing::lookAt({0, 0, 1.5}, {5, 0, 1}),
                  testing::defaultIntrinsics(188, 108, 94, 0.5, 8.0), 188, 108, &f);
  ASSERT_TRUE(mapper.integrate(f.frame).ok());
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("gs_mapper_test_" + std::to_string(getpid()) + ".gstsdf"))
                               .string();
  ASSERT_TRUE(mapper.save(path).ok());
  Mapper other(Mapper::Config{});
  ASSERT_TRUE(other.load(path).ok());
  EXPECT_EQ(other.layer().checksum(), mapper.layer().checksum());
  EXPECT_EQ(other.ises().ises(), mapper.ises().ises());
  EXPECT_EQ(other.mesh().extract().triangles.size(), mapper.mesh().extract().triangles.size());
  std::filesystem::remove(path);
  EXPECT_EQ(other.load(path).code, ErrorCode::kIo);
}

}  // namespace
}  // namespace gs::mapping

namespace gs::mapping {
namespace {

// Six views around the box, as a UAV would take them (each frame views its own buffer).
struct SixViews {
  SixViews() {
    for (int i = 0; i < 6; ++i) {
      const double a = -0.6 + 0.25 * i;
      const Eigen::Vector3d eye(5.5 - 5.0 * std::cos(a), 5.0 * std::sin(a), 1.5);
      testing::render(scene(), testing::lookAt(eye, {5.5, 0, 1}),
                      testing::defaultIntrinsics(188, 108, 94, 0.5, 8.0), 188, 108, &rendered[i]);
    }
  }
  const DepthFrame& operator[](size_t i) const { return rendered[i].frame; }
  size_t size() const { return 6; }
  testing::RenderedFrame rendered[6];
};

std::string hitBytes(const Mapper& m) {
  std::ostringstream tsdf, hits;
  EXPECT_TRUE(m.saveState(tsdf, hits).ok());
  return hits.str();
}

TEST(Mapper, CheckpointThenTheRestEqualsEveryFrame) {
  const SixViews frames;
  Mapper all(config()), first_half(config()), resumed(config());
  for (size_t i = 0; i < frames.size(); ++i) {
    const IntegrationResult r = all.integrate(frames[i]);
    ASSERT_TRUE(r.ok()) << r.status.message;
  }
  for (size_t i = 0; i < 3; ++i) ASSERT_TRUE(first_half.integrate(frames[i]).ok());
  std::stringstream tsdf, hits;
  ASSERT_TRUE(first_half.saveState(tsdf, hits).ok());
  ASSERT_TRUE(resumed.loadState(tsdf, hits).ok());
  EXPECT_EQ(resumed.layer().checksum(), first_half.layer().checksum());
  EXPECT_EQ(hitBytes(resumed), hitBytes(first_half));
  for (size_t i = 3; i < frames.size(); ++i) ASSERT_TRUE(resumed.integrate(frames[i]).ok());
  EXPECT_EQ(resumed.layer().checksum(), all.layer().checksum());
  EXPECT_EQ(hitBytes(resumed), hitBytes(all));
  EXPECT_GT(all.hits().numObstacleVoxels(), 0u);
  EXPECT_EQ(resumed.hits().numObstacleVoxels(), all.hits().numObstacleVoxels());
  EXPECT_EQ(resumed.ises().ises(), all.ises().ises());
  EXPECT_EQ(resumed.mesh().extract().triangles.size(), all.mesh().extract().triangles.size());
  for (double x = 0.5; x < 9; x += 0.7) {
    const Eigen::Vector3d p(x, 0.3, 1.2);
    EXPECT_EQ(resumed.collision().distance(p), all.collision().distance(p)) << x;
  }
}

TEST(Mapper, DamagedCheckpointChangesNothing) {
  const SixViews frames;
  Mapper source(config()), target(config());
  ASSERT_TRUE(source.integrate(frames[0]).ok());
  ASSERT_TRUE(target.integrate(frames[5]).ok());
  std::ostringstream tsdf, hits;
  ASSERT_TRUE(source.saveState(tsdf, hits).ok());
  const std::uint64_t before = target.layer().checksum();
  const std::string hits_before = hitBytes(target);
  std::string damaged = hits.str();
  damaged[damaged.size() / 2] ^= 0x40;
  std::istringstream t1(tsdf.str()), h1(damaged);
  const Status s = target.loadState(t1, h1);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("checksum"), std::string::npos) << s.message;
  std::istringstream t2(tsdf.str()), h2(hits.str().substr(0, 20));
  EXPECT_FALSE(target.loadState(t2, h2).ok());
  EXPECT_EQ(target.layer().checksum(), before);
  EXPECT_EQ(hitBytes(target), hits_before);
}

}  // namespace
}  // namespace gs::mapping
