// MapPipeline: frames reach the map through one worker, lockstep frames wait until released
// and then integrate in (UAV, sequence) order whatever order they arrived in, a full queue
// drops rather than blocks, and each planning round receives the changed blocks once.
#include "gs/server/map_pipeline.h"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <sstream>
#include <thread>

#include "gs/mapping/serialization.h"

namespace gs::server {
namespace {

protocol::CameraModel camera() {
  protocol::CameraModel c;
  c.width = 64;
  c.height = 48;
  c.fx = c.fy = 40;
  c.cx = 32;
  c.cy = 24;
  c.min_range_m = 0.3;
  c.max_range_m = 6.0;
  return c;  // optical frame = body frame: looking along +z
}

// A wall 2.5 m ahead, seen from x = `x_m` (frames overlap, so integration order matters).
protocol::DepthFrame wallFrame(uint32_t uav, uint64_t seq, double x_m) {
  protocol::DepthFrame f;
  f.uav_id = uav;
  f.seq = seq;
  f.T_W_B.translation = Eigen::Vector3d(x_m, 0, 0);
  f.image.width = 64;
  f.image.height = 48;
  f.image.depth_mm.assign(64 * 48, static_cast<uint16_t>(2500 + 7 * seq + 13 * uav));
  return f;
}

mapping::MapperConfig smallMap() {
  mapping::MapperConfig c;
  c.layer.voxel_size = 0.1;
  return c;
}

std::string layerBytes(const MapPipeline& p) {
  std::ostringstream out;
  p.read([&](const mapping::Mapper& m) { EXPECT_TRUE(mapping::saveLayer(m.layer(), out).ok()); });
  return out.str();
}

TEST(MapPipeline, IntegratesCountsAndHandsChangedBlocksToOneRound) {
  MapPipeline p(smallMap(), {}, nullptr);
  ASSERT_FALSE(p.submit(wallFrame(0, 1, 0.0), camera(), /*hold=*/false));
  p.waitIdle();
  EXPECT_EQ(p.counts().integrated, 1u);
  EXPECT_EQ(p.integrationMs().size(), 1u);
  const size_t changed = p.update([](const mapping::Mapper& m, const auto& blocks) {
    EXPECT_GT(m.layer().numBlocks(), 0u);
    return blocks.size();
  });
  EXPECT_GT(changed, 0u);
  // Nothing integrated since: the next round gets no blocks.
  EXPECT_EQ(p.update([](const mapping::Mapper&, const auto& blocks) { return blocks.size(); }), 0u);
}

// A round reads one consistent map: frames wait for it. REST and the other readers do not.
TEST(MapPipeline, ReadersReadDuringARoundWhileFramesWaitForIt) {
  MapPipeline p(smallMap(), {}, nullptr);
  ASSERT_FALSE(p.submit(wallFrame(0, 1, 0.0), camera(), /*hold=*/false));
  p.waitIdle();
  std::promise<size_t> read_done;
  std::thread reader;  // joined after the round: a reader stuck behind it must not hang the test
  p.update([&](const mapping::Mapper& m, const auto&) {
    const size_t blocks = m.layer().numBlocks();
    reader = std::thread([&] {
      read_done.set_value(p.read([](const mapping::Mapper& r) { return r.layer().numBlocks(); }));
    });
    auto seen = read_done.get_future();
    const bool read_in_round = seen.wait_for(std::chrono::seconds(5)) == std::future_status::ready;
    EXPECT_TRUE(read_in_round) << "a read waited for the round";
    if (read_in_round) {
      EXPECT_EQ(seen.get(), blocks);
    }
    // A frame arriving now is queued, not integrated under the round's feet.
    EXPECT_FALSE(p.submit(wallFrame(0, 2, 0.5), camera(), /*hold=*/false));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    EXPECT_EQ(p.counts().integrated, 1u);
    EXPECT_EQ(m.layer().numBlocks(), blocks);
    return 0;
  });
  reader.join();
  p.waitIdle();
  EXPECT_EQ(p.counts().integrated, 2u);
}

TEST(MapPipeline, HeldFramesWaitAndIntegrateInUavSequenceOrder) {
  MapPipeline held(smallMap(), {}, nullptr);
  // Arrival order scrambled across UAVs and sequences.
  const std::vector<std::pair<uint32_t, uint64_t>> arrivals = {{2, 1}, {0, 2}, {1, 1}, {0, 1}};
  for (const auto& [uav, seq] : arrivals) {
    ASSERT_FALSE(held.submit(wallFrame(uav, seq, 0.3 * uav), camera(), /*hold=*/true));
  }
  held.waitIdle();
  EXPECT_EQ(held.counts().integrated, 0u);
  EXPECT_EQ(held.queued(), 4u);
  held.releaseHeld();
  held.waitIdle();
  EXPECT_EQ(held.counts().integrated, 4u);

  MapPipeline ordered(smallMap(), {}, nullptr);
  for (const auto& [uav, seq] :
       std::vector<std::pair<uint32_t, uint64_t>>{{0, 1}, {0, 2}, {1, 1}, {2, 1}}) {
    ASSERT_FALSE(ordered.submit(wallFrame(uav, seq, 0.3 * uav), camera(), false));
    ordered.waitIdle();
  }
  EXPECT_EQ(layerBytes(held), layerBytes(ordered));

  MapPipeline arrival(smallMap(), {}, nullptr);
  for (const auto& [uav, seq] : arrivals) {
    ASSERT_FALSE(arrival.submit(wallFrame(uav, seq, 0.3 * uav), camera(), false));
    arrival.waitIdle();
  }
  // The order is what makes the two equal: in arrival order the map differs.
  EXPECT_NE(layerBytes(arrival), layerBytes(ordered));
}

TEST(MapPipeline, AFullQueueDropsTheFrameAndSaysSo) {
  MapPipeline p(smallMap(), MapPipelineConfig{2}, nullptr);
  ASSERT_FALSE(p.submit(wallFrame(0, 1, 0), camera(), true));
  ASSERT_FALSE(p.submit(wallFrame(0, 2, 0), camera(), true));
  const auto e = p.submit(wallFrame(0, 3, 0), camera(), true);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->field, "queue");
  EXPECT_EQ(p.counts().dropped, 1u);
  p.releaseHeld();
  p.waitIdle();
  EXPECT_EQ(p.counts().integrated, 2u);
}

TEST(MapPipeline, AFrameTheMapRefusesIsCountedAndChangesNothing) {
  MapPipeline p(smallMap(), {}, nullptr);
  auto bad = camera();
  bad.fx = 0;  // the mapper refuses zero focal length
  ASSERT_FALSE(p.submit(wallFrame(0, 1, 0), bad, false));
  p.waitIdle();
  EXPECT_EQ(p.counts().rejected, 1u);
  EXPECT_EQ(p.counts().integrated, 0u);
  EXPECT_EQ(p.read([](const mapping::Mapper& m) { return m.layer().numBlocks(); }), 0u);
}

}  // namespace
}  // namespace gs::server
