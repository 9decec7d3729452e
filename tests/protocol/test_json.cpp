// JSON decoding errors name the field; base64 depth codec is exact.

#include "gs/protocol/json.h"

#include <gtest/gtest.h>

#include "sample_messages.h"

namespace gs::protocol {
namespace {

using namespace gs::protocol::testing;
using nlohmann::json;

template <typename Msg>
void expectJsonError(const json& j, const std::string& field) {
  Result<Msg> r = fromJson<Msg>(j);
  ASSERT_FALSE(r.ok()) << "expected an error naming " << field;
  EXPECT_EQ(r.error().field, field) << r.error().message();
}

TEST(Json, MalformedTextIsAnError) {
  Result<UavHello> r = fromJsonText<UavHello>("{\"uav_id\": 3,");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().reason.find("malformed"), std::string::npos);
}

TEST(Json, NotAnObject) { expectJsonError<StepDone>(json::array({1, 2}), ""); }

TEST(Json, MissingFieldsAreNamed) {
  json j = toJson(sampleHello());
  j["camera"].erase("fy");
  expectJsonError<UavHello>(j, "camera.fy");
  j = toJson(sampleHello());
  j["camera"]["T_B_C"]["rotation"].erase("w");
  expectJsonError<UavHello>(j, "camera.T_B_C.rotation.w");
  j = toJson(sampleState());
  j.erase("plan_id");
  expectJsonError<UavState>(j, "plan_id");
}

TEST(Json, WrongTypesAreNamed) {
  json j = toJson(samplePath());
  j["waypoints"][1]["capture"] = "yes";
  expectJsonError<PathAssignment>(j, "waypoints[1].capture");
  j = toJson(samplePath(3));
  j["waypoints"][0].erase("hold_s");
  expectJsonError<PathAssignment>(j, "waypoints[0].hold_s");
  j = toJson(samplePath());
  j["waypoints"][0]["x"] = nullptr;  // how NaN comes out of nlohmann
  expectJsonError<PathAssignment>(j, "waypoints[0].x");
  j = toJson(sampleState());
  j["velocity_W"] = json::array({1, 2});
  expectJsonError<UavState>(j, "velocity_W");
  j = toJson(sampleTick());
  j["step_id"] = 1.5;
  expectJsonError<ClockTick>(j, "step_id");
}

TEST(Json, IntegersOutOfRangeAreNamed) {
  json j = toJson(sampleFrame(2, 2));
  j["uav_id"] = uint64_t{1} << 40;
  expectJsonError<DepthFrame>(j, "uav_id");
  j = toJson(sampleFrame(2, 2));
  j["seq"] = -1;
  expectJsonError<DepthFrame>(j, "seq");
  j = toJson(sampleFrame(2, 2));
  j["image"]["width"] = -3;
  expectJsonError<DepthFrame>(j, "image.width");
}

TEST(Json, UnknownEnumStringsAreNamed) {
  json j = toJson(sampleState());
  j["status"] = "hovering";
  expectJsonError<UavState>(j, "status");
  j = toJson(sampleMission());
  j["phase"] = 1;
  expectJsonError<MissionState>(j, "phase");
}

TEST(Json, BadBase64IsNamed) {
  json j = toJson(sampleFrame(2, 2));
  j["image"]["depth_mm_b64"] = "abc";
  expectJsonError<DepthFrame>(j, "image.depth_mm_b64");
  j["image"]["depth_mm_b64"] = "ab!d";
  expectJsonError<DepthFrame>(j, "image.depth_mm_b64");
  j["image"]["depth_mm_b64"] = "AAAA";  // three bytes: not whole uint16 samples
  expectJsonError<DepthFrame>(j, "image.depth_mm_b64");
}

TEST(Json, FrameWithoutDepthDecodesWithEmptyImage) {
  const DepthFrame f = sampleFrame(4, 3);
  Result<DepthFrame> r = fromJson<DepthFrame>(toJson(f, /*include_depth=*/false));
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->image.width, 4u);
  EXPECT_EQ(r->image.height, 3u);
  EXPECT_TRUE(r->image.depth_mm.empty());
  EXPECT_EQ(r->T_W_B, f.T_W_B);
}

TEST(Json, Base64MatchesKnownVectorsAndRoundTrips) {
  // Little-endian bytes: 0x6548 -> "He", 0x6c6c -> "ll", 0x006f -> "o\0".
  EXPECT_EQ(base64Encode({0x6548, 0x6c6c, 0x006f}), "SGVsbG8A");
  EXPECT_EQ(base64Encode({}), "");
  EXPECT_EQ(base64Encode({0x0201}), "AQI=");
  for (size_t n : {0, 1, 2, 3, 4, 5, 1001}) {
    std::vector<uint16_t> v = sampleImage(static_cast<uint32_t>(n), 1, 3).depth_mm;
    Result<std::vector<uint16_t>> back = base64DecodeU16(base64Encode(v));
    ASSERT_TRUE(back.ok()) << n;
    EXPECT_EQ(*back, v);
  }
}

TEST(Json, EnumStringsRoundTrip) {
  for (int i = 0; i < kUavStatusCount; ++i) {
    auto s = static_cast<UavStatus>(i);
    EXPECT_EQ(*uavStatusFromString(toString(s)), s);
  }
  for (int i = 0; i < kMissionPhaseCount; ++i) {
    auto p = static_cast<MissionPhase>(i);
    EXPECT_EQ(*missionPhaseFromString(toString(p)), p);
  }
}

}  // namespace
}  // namespace gs::protocol
