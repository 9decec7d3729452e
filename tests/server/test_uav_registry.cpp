#include "gs/server/uav_registry.h"

#include <gtest/gtest.h>

#include "registry_fixtures.h"

namespace gs::server {
namespace {

using test::frame;
using test::hello;

TEST(UavRegistry, RegistersAndRefusesOtherProtocolVersionNamingBoth) {
  UavRegistry reg;
  EXPECT_FALSE(reg.registerUav(hello(1)));
  auto bad = hello(2);
  bad.protocol_version = protocol::kProtocolVersion + 1;
  auto e = reg.registerUav(bad);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->field, "protocol_version");
  EXPECT_NE(e->reason.find(std::to_string(protocol::kProtocolVersion)), std::string::npos);
  EXPECT_NE(e->reason.find(std::to_string(protocol::kProtocolVersion + 1)), std::string::npos);
  EXPECT_EQ(reg.registeredCount(), 1u);
}

TEST(UavRegistry, FramesNeedRegistrationMatchingSizeAndIncreasingSeq) {
  UavRegistry reg;
  EXPECT_EQ(reg.acceptFrame(frame(1, 1))->field, "uav_id");
  ASSERT_FALSE(reg.registerUav(hello(1)));
  EXPECT_FALSE(reg.acceptFrame(frame(1, 1)));
  EXPECT_EQ(reg.acceptFrame(frame(1, 1))->field, "seq");
  auto wrong_size = frame(1, 2);
  wrong_size.image.width = 4;
  wrong_size.image.depth_mm.resize(24);
  EXPECT_TRUE(reg.acceptFrame(wrong_size));
  EXPECT_FALSE(reg.acceptFrame(frame(1, 3)));
  EXPECT_EQ(reg.find(1)->frames, 2u);
  EXPECT_EQ(reg.find(1)->frames_rejected, 2u);
}

TEST(UavRegistry, LostUavComesBackAndRestartsItsSequence) {
  UavRegistry reg;
  ASSERT_FALSE(reg.registerUav(hello(1)));
  ASSERT_FALSE(reg.registerUav(hello(2)));
  ASSERT_FALSE(reg.acceptFrame(frame(1, 5)));
  reg.markLost(1);
  EXPECT_EQ(reg.activeIds(), std::vector<uint32_t>{2});
  EXPECT_TRUE(reg.acceptFrame(frame(1, 6)));
  ASSERT_FALSE(reg.registerUav(hello(1)));
  EXPECT_EQ(reg.find(1)->registrations, 2u);
  EXPECT_FALSE(reg.acceptFrame(frame(1, 1)));
  EXPECT_EQ(reg.activeCount(), 2u);
}

TEST(UavRegistry, RestartedUavReRegistersBeforeBeingLostAndRestartsItsSequence) {
  UavRegistry reg;
  ASSERT_FALSE(reg.registerUav(hello(1)));
  ASSERT_FALSE(reg.acceptFrame(frame(1, 40)));
  reg.find(1)->last_frame_seq_announced = 40;
  ASSERT_FALSE(reg.registerUav(hello(1)));  // the new process says hello again
  EXPECT_EQ(reg.find(1)->registrations, 2u);
  EXPECT_EQ(reg.find(1)->last_frame_seq_announced, 0u);
  EXPECT_FALSE(reg.acceptFrame(frame(1, 1)));
}

TEST(UavRegistry, ReRegistrationWithAnotherCameraIsRefused) {
  UavRegistry reg;
  ASSERT_FALSE(reg.registerUav(hello(1)));
  auto other = hello(1);
  other.camera.fx = 5;
  auto e = reg.registerUav(other);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->field, "camera");
}

TEST(UavRegistry, JsonReportsStatusAndCounts) {
  UavRegistry reg;
  ASSERT_FALSE(reg.registerUav(hello(3)));
  reg.markLost(3);
  const auto j = reg.toJson();
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["id"], 3);
  EXPECT_EQ(j[0]["status"], "lost");
  EXPECT_EQ(j[0]["lost"], true);
}

}  // namespace
}  // namespace gs::server
