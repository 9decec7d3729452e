// Every message survives domain -> IDL -> domain -> JSON text -> domain unchanged.

#include "idl_convert.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>

#include "gs/protocol/json.h"
#include "gs/protocol/validation.h"
#include "sample_messages.h"

namespace gs::protocol {
namespace {

using namespace gs::protocol::testing;

template <typename Msg>
void expectRoundTrip(const Msg& original) {
  ASSERT_FALSE(validate(original)) << validate(original)->message();
  idl::Encoded<Msg> encoded;
  idl::encode(original, encoded);
  Result<Msg> from_idl = idl::decode(encoded.sample);
  ASSERT_TRUE(from_idl.ok()) << from_idl.error().message();
  EXPECT_EQ(*from_idl, original);

  const std::string text = toJson(*from_idl).dump();
  Result<Msg> from_json = fromJsonText<Msg>(text);
  ASSERT_TRUE(from_json.ok()) << from_json.error().message();
  EXPECT_EQ(*from_json, original);

  // And back onto the wire once more: the IDL fields match the first encoding.
  idl::Encoded<Msg> again;
  idl::encode(*from_json, again);
  Result<Msg> final_msg = idl::decode(again.sample);
  ASSERT_TRUE(final_msg.ok());
  EXPECT_EQ(*final_msg, original);
}

TEST(IdlConvert, UavHelloRoundTrips) { expectRoundTrip(sampleHello()); }
TEST(IdlConvert, DepthFrameRoundTrips) { expectRoundTrip(sampleFrame()); }
TEST(IdlConvert, OddSizedDepthFrameRoundTrips) { expectRoundTrip(sampleFrame(3, 1, 11)); }
TEST(IdlConvert, UavStateRoundTrips) {
  UavState s = sampleState();
  for (int i = 0; i < kUavStatusCount; ++i) {
    s.status = static_cast<UavStatus>(i);
    expectRoundTrip(s);
  }
}
TEST(IdlConvert, PathAssignmentRoundTrips) { expectRoundTrip(samplePath()); }
TEST(IdlConvert, EmptyPathAssignmentRoundTrips) { expectRoundTrip(samplePath(0)); }
TEST(IdlConvert, MissionStateRoundTrips) {
  MissionState m = sampleMission();
  for (int i = 0; i < kMissionPhaseCount; ++i) {
    m.phase = static_cast<MissionPhase>(i);
    expectRoundTrip(m);
  }
}
TEST(IdlConvert, ClockTickRoundTrips) { expectRoundTrip(sampleTick()); }
TEST(IdlConvert, StepDoneRoundTrips) { expectRoundTrip(sampleStepDone()); }

TEST(IdlConvert, DepthEncodingBorrowsTheDomainBuffer) {
  const DepthFrame f = sampleFrame(8, 4);
  idl::Encoded<DepthFrame> e;
  idl::encode(f, e);
  EXPECT_EQ(e.sample.depth_mm._buffer, f.image.depth_mm.data());
  EXPECT_FALSE(e.sample.depth_mm._release);  // DDS must never free domain memory
  EXPECT_EQ(e.sample.depth_mm._length, 32u);
}

TEST(IdlConvert, OutOfRangeEnumsAreRejectedNamingTheField) {
  idl::Encoded<UavState> s;
  idl::encode(sampleState(), s);
  s.sample.status = static_cast<gs_idl_UavStatus>(9);
  Result<UavState> r = idl::decode(s.sample);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "status");

  idl::Encoded<MissionState> m;
  idl::encode(sampleMission(), m);
  m.sample.phase = static_cast<gs_idl_MissionPhase>(-1);
  Result<MissionState> rm = idl::decode(m.sample);
  ASSERT_FALSE(rm.ok());
  EXPECT_EQ(rm.error().field, "phase");
}

// Found by fuzz/fuzz_dds_sample: decode() loaded the enum fields as their C enum types, which
// for a value outside the enumerators' bit range (MissionPhase 0..3: 6; any value above 7 for
// UavStatus) is undefined behaviour, reported by UBSan, before the range check could refuse it.
// The values are written as the raw 32-bit integers a sample carries.
TEST(IdlConvert, EnumValuesOutsideTheEnumTypesRangeAreRejectedWithoutUndefinedBehaviour) {
  for (const int32_t raw : {5, 6, 100, -7, INT32_MIN, INT32_MAX}) {
    idl::Encoded<MissionState> m;
    idl::encode(sampleMission(), m);
    std::memcpy(&m.sample.phase, &raw, sizeof raw);
    Result<MissionState> rm = idl::decode(m.sample);
    ASSERT_FALSE(rm.ok()) << raw;
    EXPECT_EQ(rm.error().field, "phase");
    EXPECT_NE(rm.error().reason.find(std::to_string(raw)), std::string::npos) << rm.error().reason;

    idl::Encoded<StepDone> d;
    idl::encode(sampleStepDone(), d);
    std::memcpy(&d.sample.state.status, &raw, sizeof raw);
    Result<StepDone> rd = idl::decode(d.sample);
    ASSERT_FALSE(rd.ok()) << raw;
  }
}

TEST(IdlConvert, SequenceWithLengthButNoBufferIsRejected) {
  idl::Encoded<DepthFrame> e;
  const DepthFrame f = sampleFrame(4, 4);
  idl::encode(f, e);
  e.sample.depth_mm._buffer = nullptr;
  Result<DepthFrame> r = idl::decode(e.sample);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "image.depth_mm");
}

TEST(IdlConvert, DdsAllocatedSequencesDecodeAndFree) {
  // A sample as Cyclone would allocate it (dds_alloc'ed buffer, _release = true), freed with
  // the descriptor after decoding: ASan/valgrind builds catch a wrong free here.
  auto* s = static_cast<gs_idl_PathAssignment*>(dds_alloc(sizeof(gs_idl_PathAssignment)));
  s->uav_id = 2;
  s->plan_id = 3;
  s->waypoints._length = s->waypoints._maximum = 2;
  s->waypoints._buffer = dds_sequence_gs_idl_Waypoint_allocbuf(2);
  s->waypoints._release = true;
  s->waypoints._buffer[0] = {1, 2, 3, 0.5, true, 0.0};
  s->waypoints._buffer[1] = {4, 5, 6, -0.5, false, 2.5};
  Result<PathAssignment> r = idl::decode(*s);
  dds_sample_free(s, &gs_idl_PathAssignment_desc, DDS_FREE_ALL);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->waypoints.size(), 2u);
  EXPECT_EQ(r->waypoints[1].position_W, Eigen::Vector3d(4, 5, 6));
  EXPECT_TRUE(r->waypoints[0].capture);
  EXPECT_EQ(r->waypoints[1].hold_s, 2.5);
}

}  // namespace
}  // namespace gs::protocol
