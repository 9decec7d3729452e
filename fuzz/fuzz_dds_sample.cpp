// libFuzzer harness: the DDS side's sample conversion and validation — idl::decode of every
// wire type (what the station does with each sample Cyclone hands it), then protocol::validate
// (and, for depth frames, the check against a registered camera). Input: the sample's fields,
// taken in order by FuzzedDataProvider; doubles are raw bit patterns (NaN, infinities,
// denormals); enum fields get any 32-bit value (mostly small ones), written as the raw integer a
// sample carries, so also the ones the IDL does not name; a sequence gets a length and its
// elements, or sometimes a length with no buffer. A sample that decodes and validates must encode
// and decode to the same message.

#include <fuzzer/FuzzedDataProvider.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "fuzz_check.h"
#include "gs/protocol/validation.h"
#include "idl_convert.h"

namespace {

using namespace gs::protocol;

double rawDouble(FuzzedDataProvider& in) {
  const uint64_t bits = in.ConsumeIntegral<uint64_t>();
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

// A double that is usually plausible (so validation passes often enough to reach the round
// trip) and sometimes any bit pattern.
double anyDouble(FuzzedDataProvider& in) {
  if (in.ConsumeBool()) return rawDouble(in);
  return static_cast<double>(in.ConsumeIntegral<int16_t>()) / 64.0;
}

// Stores a raw 32-bit value into an IDL enum field without an enum-typed store.
template <typename Enum>
void rawEnum(FuzzedDataProvider& in, Enum* e) {
  static_assert(sizeof(Enum) == sizeof(int32_t));
  const int32_t v =
      in.ConsumeBool() ? in.ConsumeIntegral<int32_t>() : in.ConsumeIntegralInRange(0, 7);
  std::memcpy(e, &v, sizeof v);
}

gs_idl_Vec3 vec(FuzzedDataProvider& in) { return {anyDouble(in), anyDouble(in), anyDouble(in)}; }

gs_idl_Pose pose(FuzzedDataProvider& in) {
  gs_idl_Pose p{};
  p.position = vec(in);
  if (in.ConsumeBool()) {
    p.orientation = {0.0, 0.0, 0.0, 1.0};
  } else {
    p.orientation = {anyDouble(in), anyDouble(in), anyDouble(in), anyDouble(in)};
  }
  return p;
}

gs_idl_CameraModel camera(FuzzedDataProvider& in) {
  gs_idl_CameraModel c{};
  c.width = in.ConsumeBool() ? in.ConsumeIntegral<uint32_t>() : in.ConsumeIntegralInRange(0u, 64u);
  c.height = in.ConsumeBool() ? in.ConsumeIntegral<uint32_t>() : in.ConsumeIntegralInRange(0u, 64u);
  c.fx = anyDouble(in);
  c.fy = anyDouble(in);
  c.cx = anyDouble(in);
  c.cy = anyDouble(in);
  c.min_range = anyDouble(in);
  c.max_range = anyDouble(in);
  c.T_B_C = pose(in);
  return c;
}

gs_idl_UavState state(FuzzedDataProvider& in) {
  gs_idl_UavState s{};
  s.uav_id = in.ConsumeIntegral<uint32_t>();
  s.stamp_ns = in.ConsumeIntegral<int64_t>();
  s.T_W_B = pose(in);
  s.velocity_W = vec(in);
  rawEnum(in, &s.status);
  s.plan_id = in.ConsumeIntegral<uint64_t>();
  s.waypoint_index = in.ConsumeIntegral<uint32_t>();
  s.distance_flown = anyDouble(in);
  return s;
}

// Elements for a sequence: a length, and either that many elements or (rarely) no buffer.
template <typename T, typename Make>
T* sequence(FuzzedDataProvider& in, uint32_t max, std::vector<T>& storage, uint32_t* length,
            Make make) {
  *length = in.ConsumeIntegralInRange<uint32_t>(0, max);
  if (*length > 0 && in.ConsumeIntegralInRange(0, 15) == 0) return nullptr;
  storage.clear();
  for (uint32_t i = 0; i < *length; ++i) storage.push_back(make());
  return storage.data();
}

template <typename Msg, typename Sample>
void roundTrip(const Sample& sample, const CameraModel* registered = nullptr) {
  Result<Msg> decoded = idl::decode(sample);
  if (!decoded.ok()) {
    GS_FUZZ_CHECK(!decoded.error().reason.empty());
    return;
  }
  if (validate(*decoded)) return;
  if constexpr (std::is_same_v<Msg, DepthFrame>) {
    if (registered != nullptr) (void)validateFrameMatchesCamera(*decoded, *registered);
  }
  idl::Encoded<Msg> encoded;
  idl::encode(*decoded, encoded);
  Result<Msg> again = idl::decode(encoded.sample);
  GS_FUZZ_CHECK(again.ok());
  GS_FUZZ_CHECK(*again == *decoded);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  switch (in.ConsumeIntegralInRange(0, 6)) {
    case 0: {
      gs_idl_UavHello s{};
      s.uav_id = in.ConsumeIntegral<uint32_t>();
      s.protocol_version = in.ConsumeBool() ? kProtocolVersion : in.ConsumeIntegral<uint32_t>();
      s.camera = camera(in);
      roundTrip<UavHello>(s);
      break;
    }
    case 1: {
      gs_idl_DepthFrame s{};
      const gs_idl_CameraModel cam = camera(in);
      s.uav_id = in.ConsumeIntegral<uint32_t>();
      s.seq = in.ConsumeIntegral<uint64_t>();
      s.stamp_ns = in.ConsumeIntegral<int64_t>();
      s.T_W_B = pose(in);
      s.width = in.ConsumeBool() ? cam.width : in.ConsumeIntegral<uint32_t>();
      s.height = in.ConsumeBool() ? cam.height : in.ConsumeIntegral<uint32_t>();
      std::vector<uint16_t> depth;
      s.depth_mm._buffer = sequence(in, 4096, depth, &s.depth_mm._length,
                                    [&] { return in.ConsumeIntegral<uint16_t>(); });
      s.depth_mm._maximum = s.depth_mm._length;
      gs_idl_UavHello hello{};
      hello.camera = cam;
      const Result<UavHello> registered = idl::decode(hello);
      roundTrip<DepthFrame>(s, registered.ok() ? &registered->camera : nullptr);
      break;
    }
    case 2:
      roundTrip<UavState>(state(in));
      break;
    case 3: {
      gs_idl_PathAssignment s{};
      s.uav_id = in.ConsumeIntegral<uint32_t>();
      s.plan_id = in.ConsumeIntegral<uint64_t>();
      std::vector<gs_idl_Waypoint> waypoints;
      s.waypoints._buffer = sequence(in, 512, waypoints, &s.waypoints._length, [&] {
        return gs_idl_Waypoint{anyDouble(in), anyDouble(in),    anyDouble(in),
                               anyDouble(in), in.ConsumeBool(), anyDouble(in)};
      });
      s.waypoints._maximum = s.waypoints._length;
      roundTrip<PathAssignment>(s);
      break;
    }
    case 4: {
      gs_idl_MissionState s{};
      rawEnum(in, &s.phase);
      s.sim_time_ns = in.ConsumeIntegral<int64_t>();
      s.ises_left = in.ConsumeIntegral<uint32_t>();
      s.frames_integrated = in.ConsumeIntegral<uint64_t>();
      roundTrip<MissionState>(s);
      break;
    }
    case 5: {
      gs_idl_ClockTick s{};
      s.step_id = in.ConsumeIntegral<uint64_t>();
      s.sim_time_ns = in.ConsumeIntegral<int64_t>();
      s.step_ns = in.ConsumeIntegral<int64_t>();
      s.hold_ns = in.ConsumeIntegral<int64_t>();
      std::vector<gs_idl_PlanRef> plans;
      s.plans._buffer = sequence(in, 256, plans, &s.plans._length, [&] {
        return gs_idl_PlanRef{in.ConsumeIntegral<uint32_t>(), in.ConsumeIntegral<uint64_t>()};
      });
      s.plans._maximum = s.plans._length;
      roundTrip<ClockTick>(s);
      break;
    }
    default: {
      gs_idl_StepDone s{};
      s.uav_id = in.ConsumeIntegral<uint32_t>();
      s.step_id = in.ConsumeIntegral<uint64_t>();
      s.last_frame_seq = in.ConsumeIntegral<uint64_t>();
      s.state = state(in);
      if (in.ConsumeBool()) s.state.uav_id = s.uav_id;
      roundTrip<StepDone>(s);
      break;
    }
  }
  return 0;
}
