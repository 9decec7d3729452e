#include "gs/planner/gain/gain.h"

#include "planner_test_layers.h"

#include <gtest/gtest.h>

#include <thread>

namespace gs::planner {
namespace {

using mapping::VoxelState;

// Open box with an occupied occluder and an unknown (never seen) block, both between the camera
// at (1, 5, 2) and some targets.
VoxelState scene(const Eigen::Vector3d& c) {
  if (c.x() > 3.5 && c.x() < 4.0 && c.y() > 6.0 && c.y() < 7.0 && c.z() > 1.0 && c.z() < 3.0)
    return VoxelState::kOccupied;
  if (c.x() > 3.5 && c.x() < 4.0 && c.y() > 3.0 && c.y() < 4.0 && c.z() > 1.0 && c.z() < 3.0)
    return VoxelState::kUnknown;
  return VoxelState::kEmpty;
}

struct Fixture {
  test::TestWorld world;
  std::vector<IseInput> ises;
  std::vector<std::string> names;
  void add(const std::string& name, const Eigen::Vector3d& p) {
    IseInput i;
    i.voxel = world.layer->voxelIndexOf(p);
    i.position_W = world.layer->voxelCenter(i.voxel);
    i.n_v = Eigen::Vector3d(-1, 0, 0);
    ises.push_back(i);
    names.push_back(name);
  }
};

Fixture makeFixture() {
  Fixture f{
      test::makeWorld(0.25, test::box({0, 0, 0}, {14, 10, 6}), {0, 0, 0}, {56, 40, 24}, scene),
      {},
      {}};
  f.add("visible", {6, 5, 2});
  f.add("occluded", {6, 7.5, 2});
  f.add("above_vfov", {4, 5, 4.6});
  f.add("outside_hfov", {3, 8, 2});
  f.add("behind", {0.3, 5, 2});
  f.add("beyond_range", {9.6, 5, 2});
  f.add("too_close", {2.0, 5, 2});
  f.add("behind_unknown", {6, 2.5, 2});
  f.add("visible_edge", {6, 9.4, 2});  // 41.3° off axis: inside the 45° half-FOV
  return f;
}

std::vector<std::string> namesOf(const Fixture& f, const std::vector<std::uint32_t>& ids) {
  std::vector<std::string> out;
  for (std::uint32_t i : ids) out.push_back(f.names[i]);
  return out;
}

TEST(Gain, CountsOnlyIsesInFrustumRangeAndSight) {
  const Fixture f = makeFixture();
  GainConfig config;
  const std::vector<Pose4> poses = {{Eigen::Vector3d(1, 5, 2), 0.0}};
  const auto seen = visibleIses(*f.world.view, f.ises, poses, config);
  ASSERT_EQ(seen.size(), 1u);
  // Unknown voxels on the way do not block (see gain.h); the occupied occluder does.
  EXPECT_EQ(namesOf(f, seen[0]),
            (std::vector<std::string>{"visible", "behind_unknown", "visible_edge"}));
}

TEST(Gain, ClusterGainIsUnionOverTotal) {
  const Fixture f = makeFixture();
  // A second pose past the occluder sees the occluded ISE too.
  const std::vector<Pose4> poses = {{Eigen::Vector3d(1, 5, 2), 0.0},
                                    {Eigen::Vector3d(4.5, 8.5, 2), -0.3}};
  const auto seen = visibleIses(*f.world.view, f.ises, poses, GainConfig());
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_NE(std::find(seen[1].begin(), seen[1].end(), 1u), seen[1].end());
  const std::vector<const std::vector<std::uint32_t>*> sets = {&seen[0], &seen[1]};
  const std::size_t u = unionSize(sets);
  EXPECT_GE(u, seen[0].size() + 1);
  EXPECT_LE(u, seen[0].size() + seen[1].size());
  EXPECT_DOUBLE_EQ(clusterGain(u, f.ises.size()), double(u) / f.ises.size());
  EXPECT_EQ(clusterGain(0, 0), 0.0);
}

TEST(Gain, ParallelMatchesSerial) {
  const Fixture f = makeFixture();
  std::vector<Pose4> poses;
  for (int i = 0; i < 40; ++i)
    poses.push_back({Eigen::Vector3d(1 + 0.1 * i, 1 + 0.2 * i, 2), 0.05 * i});
  const auto serial = visibleIses(*f.world.view, f.ises, poses, GainConfig());
  const ParallelFor two_threads = [](std::size_t n, const std::function<void(std::size_t)>& body) {
    std::thread t([&] {
      for (std::size_t i = 0; i < n; i += 2) body(i);
    });
    for (std::size_t i = 1; i < n; i += 2) body(i);
    t.join();
  };
  EXPECT_EQ(visibleIses(*f.world.view, f.ises, poses, GainConfig(), two_threads), serial);
}

TEST(Gain, InvalidInputsGiveEmptySets) {
  const Fixture f = makeFixture();
  const std::vector<Pose4> bad = {{Eigen::Vector3d(std::nan(""), 5, 2), 0.0},
                                  {Eigen::Vector3d(1, 5, 2), std::nan("")}};
  const auto seen = visibleIses(*f.world.view, f.ises, bad, GainConfig());
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_TRUE(seen[0].empty());
  EXPECT_TRUE(seen[1].empty());
  EXPECT_TRUE(visibleIses(*f.world.view, {}, bad, GainConfig())[0].empty());
  GainConfig broken;
  broken.camera.horizontal_fov_deg = 0.0;
  EXPECT_TRUE(visibleIses(*f.world.view, f.ises, bad, broken)[0].empty());
}

}  // namespace
}  // namespace gs::planner
