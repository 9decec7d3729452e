#include "gs/mapping/serialization.h"

#include "analytic_scene.h"
#include "gs/mapping/tsdf_integrator.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <sstream>

namespace gs::mapping {
namespace {

TsdfLayer makeLayer() {
  TsdfLayer::Config c;
  c.voxel_size = 0.2;
  c.bounds.min = Eigen::Vector3d(-10, -10, -1);
  c.bounds.max = Eigen::Vector3d(10, 10, 5);
  TsdfLayer layer(c);
  testing::AnalyticScene scene;
  scene.planes.push_back({Eigen::Vector3d(-1, 0, 0), -4.0});
  testing::RenderedFrame f;
  testing::render(scene, testing::lookAt({0, 0, 1}, {1, 0, 1}),
                  testing::defaultIntrinsics(80, 60, 60, 0.2, 8.0), 80, 60, &f);
  EXPECT_TRUE(TsdfIntegrator(&layer).integrate(f.frame).ok());
  return layer;
}

TEST(Serialization, RoundTripIsExact) {
  const TsdfLayer layer = makeLayer();
  std::stringstream buf;
  ASSERT_TRUE(saveLayer(layer, buf).ok());
  TsdfLayer loaded;
  ASSERT_TRUE(loadLayer(buf, &loaded).ok());
  EXPECT_EQ(loaded.checksum(), layer.checksum());
  EXPECT_EQ(loaded.numBlocks(), layer.numBlocks());
  EXPECT_EQ(loaded.config().bounds.max, layer.config().bounds.max);
  EXPECT_EQ(loaded.voxelSize(), 0.2);
}

TEST(Serialization, CorruptTruncatedOrWrongVersionRefusedAndTargetUntouched) {
  const TsdfLayer layer = makeLayer();
  std::stringstream buf;
  ASSERT_TRUE(saveLayer(layer, buf).ok());
  const std::string good = buf.str();
  TsdfLayer target = makeLayer();
  target.allocateBlock({100, 100, 100});
  const std::uint64_t before = target.checksum();

  std::string corrupt = good;
  corrupt[good.size() / 2] ^= 0x40;
  std::stringstream c1(corrupt);
  Status s = loadLayer(c1, &target);
  EXPECT_EQ(s.code, ErrorCode::kFormat);
  EXPECT_NE(s.message.find("checksum"), std::string::npos);

  std::stringstream c2(good.substr(0, good.size() - 100));
  EXPECT_EQ(loadLayer(c2, &target).code, ErrorCode::kFormat);

  std::stringstream c3("not a layer at all, definitely not");
  EXPECT_EQ(loadLayer(c3, &target).code, ErrorCode::kFormat);
  EXPECT_EQ(target.checksum(), before);
}

TEST(Serialization, ChecksumSeesEveryVoxel) {
  TsdfLayer a = makeLayer();
  const std::uint64_t c0 = a.checksum();
  EXPECT_EQ(a.clone().checksum(), c0);
  a.mutableBlock(a.blockIndices()[3])->voxels[100].weight += 1e-3f;
  EXPECT_NE(a.checksum(), c0);
}

TEST(OctomapExport, LoadsInLiboctomapWithSameStates) {
  const TsdfLayer layer = makeLayer();
  std::stringstream buf;
  ASSERT_TRUE(exportOctomap(layer, buf).ok());
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(buf));
  EXPECT_DOUBLE_EQ(tree.getResolution(), layer.voxelSize());
  std::size_t occupied = 0, free = 0, checked = 0;
  layer.forEachBlock([&](const BlockIndex& b, const TsdfBlock& blk) {
    for (int i = 0; i < kVoxelsPerBlock; i += 7) {
      const auto g = TsdfLayer::globalOf(b, i % 8, (i / 8) % 8, i / 64);
      const VoxelState s = layer.stateOf(blk.voxels[static_cast<std::size_t>(i)]);
      const Eigen::Vector3d c = layer.voxelCenter(g);
      const octomap::OcTreeNode* n = tree.search(c.x(), c.y(), c.z());
      if (s == VoxelState::kUnknown) continue;
      ++checked;
      ASSERT_NE(n, nullptr);
      const bool occ = tree.isNodeOccupied(n);
      EXPECT_EQ(occ, s == VoxelState::kOccupied);
      (occ ? occupied : free)++;
    }
  });
  EXPECT_GT(occupied, 10u);
  EXPECT_GT(free, 100u);
  EXPECT_EQ(occupied + free, checked);
}

}  // namespace
}  // namespace gs::mapping
