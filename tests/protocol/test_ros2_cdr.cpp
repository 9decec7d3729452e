// ROS 2 wire bytes against an independent ROS 2 serializer: ros2_golden/golden.json holds the
// bytes @foxglove/rosmsg2-serialization writes for the samples below (generate.js builds the
// same samples). Both directions: our serialization equals the fixture byte for byte, and the
// fixture decodes to the sample.

#include "gs/protocol/ros2/cdr.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace gs::protocol::ros2 {
namespace {

std::map<std::string, std::vector<uint8_t>> loadGolden() {
  std::ifstream in(GS_ROS2_GOLDEN);
  const auto doc = nlohmann::json::parse(in);
  std::map<std::string, std::vector<uint8_t>> out;
  for (const auto& f : doc.at("fixtures")) {
    const std::string hex = f.at("hex");
    std::vector<uint8_t> bytes;
    for (size_t i = 0; i + 1 < hex.size(); i += 2) {
      bytes.push_back(static_cast<uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
    }
    out[f.at("type")] = bytes;
  }
  return out;
}

const std::map<std::string, std::vector<uint8_t>>& golden() {
  static const auto g = loadGolden();
  return g;
}

Header header(int32_t sec, uint32_t nanosec, std::string frame) {
  return Header{Time{sec, nanosec}, std::move(frame)};
}
const Point kPoint{1.5, -2.25, 0.001};
const Quaternion kQuaternion{0, 0, 0.7071067811865476, 0.7071067811865476};
const Pose kPose{kPoint, kQuaternion};
const PoseStamped kPoseStamped{header(12, 250000000, "map"), kPose};

TransformStamped transformStamped() {
  TransformStamped t;
  t.header = header(12, 250000000, "map");
  t.child_frame_id = "uav0/base_link";
  t.transform.translation = {1, 2, 3};
  t.transform.rotation = {0, 0, 0, 1};
  return t;
}

Marker pointsMarker() {
  Marker m;
  m.header = header(30, 0, "map");
  m.ns = "ises";
  m.id = -1;
  m.type = Marker::kPoints;
  m.scale = {0.25, 0.25, 0.25};
  m.color = {1, 0, 0, 0.5f};
  m.points = {{-3, 4.5, 2}};
  m.colors = {{0, 1, 0, 1}};
  m.text = "ISE";
  return m;
}

Marker trianglesMarker() {
  Marker m;
  m.header = header(30, 0, "map");
  m.ns = "mesh";
  m.id = 3;
  m.type = Marker::kTriangleList;
  m.scale = {1, 1, 1};
  m.color = {0.75f, 0.5f, 0.25f, 1};
  m.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0.5}};
  return m;
}

template <typename Msg>
void expectGolden(const std::string& type, const Msg& sample) {
  SCOPED_TRACE(type);
  ASSERT_TRUE(golden().count(type)) << "no fixture; regenerate ros2_golden/golden.json";
  const std::vector<uint8_t>& fixture = golden().at(type);
  EXPECT_EQ(serialize(sample), fixture);
  Result<Msg> decoded = deserialize<Msg>(fixture.data(), fixture.size());
  ASSERT_TRUE(decoded.ok()) << decoded.error().message();
  EXPECT_EQ(*decoded, sample);
}

TEST(Ros2Cdr, EveryTypeMatchesTheIndependentSerializerBothWays) {
  expectGolden("builtin_interfaces/Time", Time{-7, 123456789});
  expectGolden("std_msgs/Header", header(1700000000, 500, "map"));
  expectGolden("std_msgs/String", String{R"({"phase":"running"})"});
  expectGolden("rosgraph_msgs/Clock", Clock{Time{1896, 200000000}});
  expectGolden("geometry_msgs/Point", kPoint);
  expectGolden("geometry_msgs/Quaternion", kQuaternion);
  expectGolden("geometry_msgs/Pose", kPose);
  expectGolden("geometry_msgs/PoseStamped", kPoseStamped);
  expectGolden("geometry_msgs/TransformStamped", transformStamped());

  TFMessage tf;
  tf.transforms = {transformStamped(), transformStamped()};
  tf.transforms[1].child_frame_id = "uav12/base_link";
  tf.transforms[1].header = header(13, 1, "map");
  expectGolden("tf2_msgs/TFMessage", tf);

  Image image;
  image.header = header(5, 100, "uav0/camera");
  image.height = 2;
  image.width = 3;
  image.encoding = "16UC1";
  image.step = 6;
  image.data = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  expectGolden("sensor_msgs/Image", image);

  CameraInfo info;
  info.header = header(5, 100, "uav0/camera");
  info.height = 480;
  info.width = 640;
  info.distortion_model = "plumb_bob";
  info.d = {0, 0, 0, 0, 0};
  info.k = {525, 0, 319.5, 0, 525, 239.5, 0, 0, 1};
  info.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.p = {525, 0, 319.5, 0, 0, 525, 239.5, 0, 0, 0, 1, 0};
  expectGolden("sensor_msgs/CameraInfo", info);

  Path path;
  path.header = header(40, 0, "map");
  path.poses = {kPoseStamped, kPoseStamped};
  path.poses[1].header = header(41, 0, "map:capture");
  expectGolden("nav_msgs/Path", path);

  expectGolden("visualization_msgs/Marker", pointsMarker());
  expectGolden("visualization_msgs/MarkerArray", MarkerArray{{trianglesMarker(), pointsMarker()}});
}

TEST(Ros2Cdr, TypeNamesAreTheOnesRos2Registers) {
  EXPECT_STREQ(ddsTypeName<Path>(), "nav_msgs::msg::dds_::Path_");
  EXPECT_STREQ(ddsTypeName<Image>(), "sensor_msgs::msg::dds_::Image_");
  EXPECT_STREQ(ddsTypeName<TFMessage>(), "tf2_msgs::msg::dds_::TFMessage_");
  EXPECT_STREQ(ddsTypeName<MarkerArray>(), "visualization_msgs::msg::dds_::MarkerArray_");
  EXPECT_STREQ(ddsTypeName<String>(), "std_msgs::msg::dds_::String_");
  EXPECT_STREQ(ddsTypeName<Clock>(), "rosgraph_msgs::msg::dds_::Clock_");
}

TEST(Ros2Cdr, BigEndianDecodesToTheSameValue) {
  // A big-endian Time: header 00 00, sec = -7, nanosec = 5.
  const std::vector<uint8_t> be = {0, 0, 0, 0, 0xff, 0xff, 0xff, 0xf9, 0, 0, 0, 5};
  Result<Time> t = deserialize<Time>(be.data(), be.size());
  ASSERT_TRUE(t.ok()) << t.error().message();
  EXPECT_EQ(*t, (Time{-7, 5}));
}

TEST(Ros2Cdr, MalformedBytesAreRefusedWithAReason) {
  const std::vector<uint8_t>& path = golden().at("nav_msgs/Path");
  // Every truncation of a valid Path is refused (never read past the end).
  for (size_t n = 0; n < path.size(); ++n) {
    Result<Path> r = deserialize<Path>(path.data(), n);
    EXPECT_FALSE(r.ok()) << "accepted " << n << " of " << path.size() << " bytes";
  }
  // A sequence length far beyond the data.
  std::vector<uint8_t> bad = path;
  bad[4 + 16] = 0xff;  // the poses count (after stamp 8 + frame_id "map" 8)
  bad[4 + 17] = 0xff;
  EXPECT_FALSE((deserialize<Path>(bad.data(), bad.size()).ok()));
  // A header without a body (found by fuzz_ros2: the empty body reached Cyclone as null).
  const std::vector<uint8_t> header_only = {0, 1, 0, 0};
  EXPECT_FALSE(deserialize<CameraInfo>(header_only.data(), header_only.size()).ok());
  // Not CDR at all, and XCDR2 (ROS 2 sends XCDR1 only).
  const std::vector<uint8_t> pl = {0, 3, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(deserialize<Time>(pl.data(), pl.size()).error().field, "encapsulation");
  const std::vector<uint8_t> xcdr2 = {0, 7, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0};
  EXPECT_FALSE(deserialize<Time>(xcdr2.data(), xcdr2.size()).ok());
  // Trailing garbage beyond padding, and a sample over the size limit.
  std::vector<uint8_t> longer = golden().at("builtin_interfaces/Time");
  longer.insert(longer.end(), 8, 0);
  EXPECT_FALSE(deserialize<Time>(longer.data(), longer.size()).ok());
  EXPECT_EQ(deserialize<Path>(path.data(), path.size(), 64).error().field, "size");
  // A bool that is neither 0 nor 1 (RegionOfInterest.do_rectify, CameraInfo's last byte).
  std::vector<uint8_t> info = golden().at("sensor_msgs/CameraInfo");
  info.back() = 7;
  EXPECT_FALSE(deserialize<CameraInfo>(info.data(), info.size()).ok());
}

}  // namespace
}  // namespace gs::protocol::ros2
