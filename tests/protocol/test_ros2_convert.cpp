// The station's messages <-> ROS 2 messages: round trips, and every refusal names its field.

#include "gs/protocol/ros2/convert.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>

namespace gs::protocol::ros2 {
namespace {

PathAssignment samplePlan() {
  PathAssignment plan;
  plan.uav_id = 2;
  plan.plan_id = 9;
  plan.waypoints = {
      {{1, 2, 3}, 0.5, false, 0.0}, {{4, -5, 6}, -2.75, true, 0.0}, {{7, 8, 9.5}, 3.0, true, 2.5}};
  return plan;
}

TEST(Ros2Convert, PlanRoundTripCarriesCaptureHoldAndYaw) {
  const PathAssignment plan = samplePlan();
  const Path path = toRosPath(plan, 12'500'000'001);
  EXPECT_EQ(path.header.frame_id, "map");
  EXPECT_EQ(path.header.stamp, (Time{12, 500'000'001}));
  ASSERT_EQ(path.poses.size(), 3u);
  EXPECT_EQ(path.poses[0].header.frame_id, "map");
  EXPECT_EQ(path.poses[1].header.frame_id, "map:capture");
  EXPECT_EQ(path.poses[2].header.stamp, (Time{2, 500'000'000}));

  Result<PathAssignment> back = fromRosPath(path, 2, 9);
  ASSERT_TRUE(back.ok()) << back.error().message();
  ASSERT_EQ(back->waypoints.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const Waypoint& a = plan.waypoints[i];
    const Waypoint& b = back->waypoints[i];
    EXPECT_EQ(b.position_W, a.position_W);
    EXPECT_NEAR(b.yaw_rad, a.yaw_rad, 1e-12);
    EXPECT_EQ(b.capture, a.capture);
    EXPECT_EQ(b.hold_s, a.hold_s);
  }
}

TEST(Ros2Convert, BadPlansAreRefusedByField) {
  const Path good = toRosPath(samplePlan(), 1);
  auto refused = [](Path p) {
    auto r = fromRosPath(p, 0, 1);
    EXPECT_FALSE(r.ok());
    return r.ok() ? std::string() : r.error().field;
  };
  Path p = good;
  p.header.frame_id = "odom";
  EXPECT_EQ(refused(p), "header.frame_id");
  p = good;
  p.poses[1].header.frame_id = "map:land";
  EXPECT_EQ(refused(p), "poses[1].header.frame_id");
  p = good;
  p.poses[0].pose.position.x = std::nan("");
  EXPECT_EQ(refused(p), "waypoints[0].x");
  p = good;
  p.poses[2].pose.orientation.w = std::numeric_limits<double>::infinity();
  EXPECT_EQ(refused(p), "poses[2].pose.orientation");
  p = good;
  p.poses[0].header.stamp.nanosec = 1'000'000'000;
  EXPECT_EQ(refused(p), "poses[0].header.stamp.nanosec");
  p = good;
  p.poses[0].header.stamp.sec = 7200;  // a two-hour hold
  EXPECT_EQ(refused(p), "waypoints[0].hold_s");
}

TEST(Ros2Convert, PoseAndTransformUseTheWorldAndBodyFrames) {
  protocol::Pose T;
  T.translation = {1, -2, 3};
  T.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const PoseStamped p = toRosPose(T, 5);
  Result<protocol::Pose> back = fromRosPose(p);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(*back, T);
  const TransformStamped t = toRosTransform(3, T, 5);
  EXPECT_EQ(t.header.frame_id, "map");
  EXPECT_EQ(t.child_frame_id, "uav3/base_link");
  EXPECT_EQ(t.transform.rotation.z, T.rotation.z());

  PoseStamped bad = p;
  bad.header.frame_id = "uav3/odom";
  EXPECT_EQ(fromRosPose(bad).error().field, "header.frame_id");
  bad = p;
  bad.pose.orientation = {0, 0, 0, 0};  // idlc's zero default, never set
  EXPECT_EQ(fromRosPose(bad).error().field, "pose.rotation");
  bad = p;
  bad.pose.position.z = 1e9;
  EXPECT_EQ(fromRosPose(bad).error().field, "pose.translation.z");
}

Image image32(uint32_t w, uint32_t h, const std::vector<float>& metres, bool big_endian) {
  Image img;
  img.width = w;
  img.height = h;
  img.encoding = "32FC1";
  img.is_bigendian = big_endian ? 1 : 0;
  img.step = w * 4;
  for (float m : metres) {
    const auto bits = std::bit_cast<uint32_t>(m);
    for (int k = 0; k < 4; ++k) {
      const int shift = big_endian ? 24 - 8 * k : 8 * k;
      img.data.push_back(static_cast<uint8_t>(bits >> shift));
    }
  }
  return img;
}

TEST(Ros2Convert, DepthIn16UC1RoundTripsAnd32FC1FollowsRep117) {
  DepthImage d;
  d.width = 3;
  d.height = 2;
  d.depth_mm = {0, 1, 500, 65535, 1234, 7};
  Result<DepthImage> back = fromRosDepth(toRosDepth(0, d, 1));
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(*back, d);

  // Big-endian 16UC1 with a padded row (step 8 for 3 pixels).
  Image be;
  be.width = 3;
  be.height = 1;
  be.encoding = "16UC1";
  be.is_bigendian = 1;
  be.step = 8;
  be.data = {0x01, 0x02, 0x00, 0x05, 0xff, 0xff, 0xaa, 0xaa};
  Result<DepthImage> b = fromRosDepth(be);
  ASSERT_TRUE(b.ok()) << b.error().message();
  EXPECT_EQ(b->depth_mm, (std::vector<uint16_t>{0x0102, 5, 0xffff}));

  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<float> metres = {1.5f, inf, -inf, std::nanf(""), 0.0f, 70.0f, 0.0004f, 2.0f};
  const std::vector<uint16_t> expected = {1500, 0, 1, 1, 1, 0, 1, 2000};
  for (bool big : {false, true}) {
    Result<DepthImage> m = fromRosDepth(image32(4, 2, metres, big));
    ASSERT_TRUE(m.ok()) << m.error().message();
    EXPECT_EQ(m->depth_mm, expected) << (big ? "big-endian" : "little-endian");
  }
}

TEST(Ros2Convert, BadDepthImagesAreRefusedByField) {
  DepthImage d;
  d.width = 4;
  d.height = 2;
  d.depth_mm.assign(8, 1000);
  const Image good = toRosDepth(0, d, 1);
  Image i = good;
  i.encoding = "rgb8";
  EXPECT_EQ(fromRosDepth(i).error().field, "encoding");
  i = good;
  i.step = 6;
  EXPECT_EQ(fromRosDepth(i).error().field, "step");
  i = good;
  i.data.pop_back();
  EXPECT_EQ(fromRosDepth(i).error().field, "data");
  i = good;
  i.is_bigendian = 2;
  EXPECT_EQ(fromRosDepth(i).error().field, "is_bigendian");
  i = good;
  i.width = 5000;
  EXPECT_EQ(fromRosDepth(i).error().field, "image.width");
}

TEST(Ros2Convert, CameraInfoGivesThePinholeAndKeepsTheMounting) {
  CameraModel mounting;
  mounting.width = 64;
  mounting.height = 48;
  mounting.fx = mounting.fy = 50;
  mounting.cx = 31.5;
  mounting.cy = 23.5;
  mounting.min_range_m = 0.3;
  mounting.max_range_m = 10;
  CameraModel seen = mounting;
  seen.fx = 52;
  seen.cx = 30;
  Result<CameraModel> c = fromRosCameraInfo(toRosCameraInfo(1, seen, 0), mounting);
  ASSERT_TRUE(c.ok()) << c.error().message();
  EXPECT_EQ(*c, seen);  // intrinsics from CameraInfo, ranges and mounting from the scenario

  CameraInfo bad = toRosCameraInfo(1, mounting, 0);
  bad.d[0] = 0.1;
  EXPECT_EQ(fromRosCameraInfo(bad, mounting).error().field, "d[0]");
  bad = toRosCameraInfo(1, mounting, 0);
  bad.k[1] = 0.5;
  EXPECT_EQ(fromRosCameraInfo(bad, mounting).error().field, "k");
  bad = toRosCameraInfo(1, mounting, 0);
  bad.roi.width = 10;
  EXPECT_EQ(fromRosCameraInfo(bad, mounting).error().field, "roi");
  bad = toRosCameraInfo(1, mounting, 0);
  bad.k[0] = -5;
  EXPECT_EQ(fromRosCameraInfo(bad, mounting).error().field.rfind("camera_info", 0), 0u);
}

TEST(Ros2Convert, StatusRoundTripsAndBadReportsAreRefused) {
  const UavReport r{UavStatus::kFlying, 12'500'000'001, 4, 37.25};
  Result<UavReport> back = fromRosStatus(toRosStatus(r));
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(*back, r);
  EXPECT_EQ(fromRosStatus(String{"not json"}).error().field, "status");
  EXPECT_EQ(fromRosStatus(String{R"({"state":"landing"})"}).error().field, "status.state");
  EXPECT_EQ(fromRosStatus(String{R"({"state":"done","waypoint":-1})"}).error().field,
            "status.waypoint");
  EXPECT_EQ(fromRosStatus(String{R"({"state":"done","distance_m":"far"})"}).error().field,
            "status.distance_m");
  EXPECT_EQ(fromRosStatus(String{std::string(2000, ' ')}).error().field, "status");
  Result<UavReport> minimal = fromRosStatus(String{R"({"state":"idle"})"});
  ASSERT_TRUE(minimal.ok());
  EXPECT_EQ(minimal->plan_stamp_ns, 0);
}

}  // namespace
}  // namespace gs::protocol::ros2
