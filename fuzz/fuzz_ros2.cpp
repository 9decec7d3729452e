// libFuzzer harness: the ROS 2 wire (issue 24). Input: one byte choosing the type (mod 8),
// then a CDR sample with its encapsulation header. What deserializes must serialize to bytes
// that deserialize to the same bytes again (byte equality holds with NaNs too), and then go
// through the station's conversions (ros2/convert.h) without crashing; what they accept must
// be what the station can use.

#include <cstddef>
#include <cstdint>

#include "fuzz_check.h"
#include "gs/protocol/ros2/cdr.h"
#include "gs/protocol/ros2/convert.h"

namespace {

using namespace gs::protocol;
using namespace gs::protocol::ros2;

template <typename Msg>
const Msg* roundTrip(const uint8_t* data, size_t size, Msg* out) {
  Result<Msg> first = deserialize<Msg>(data, size);
  if (!first.ok()) {
    GS_FUZZ_CHECK(!first.error().reason.empty());
    return nullptr;
  }
  const std::vector<uint8_t> bytes = serialize(*first);
  Result<Msg> again = deserialize<Msg>(bytes.data(), bytes.size());
  GS_FUZZ_CHECK(again.ok());
  GS_FUZZ_CHECK(serialize(*again) == bytes);
  *out = std::move(first).value();
  return out;
}

CameraModel mounting() {
  CameraModel c;
  c.width = 16;
  c.height = 12;
  c.fx = c.fy = 12;
  c.cx = 7.5;
  c.cy = 5.5;
  c.min_range_m = 0.2;
  c.max_range_m = 10;
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t type = data[0] % 8;
  ++data;
  --size;
  switch (type) {
    case 0: {
      Image m;
      if (!roundTrip(data, size, &m)) break;
      if (auto d = fromRosDepth(m); d.ok()) {
        GS_FUZZ_CHECK(d->width == m.width && d->height == m.height);
        GS_FUZZ_CHECK(d->depth_mm.size() == size_t{m.width} * m.height);
        GS_FUZZ_CHECK(!validateDepthImage(*d));
      }
      break;
    }
    case 1: {
      CameraInfo m;
      if (!roundTrip(data, size, &m)) break;
      if (auto c = fromRosCameraInfo(m, mounting()); c.ok()) GS_FUZZ_CHECK(!validateCamera(*c));
      break;
    }
    case 2: {
      PoseStamped m;
      if (!roundTrip(data, size, &m)) break;
      if (auto p = fromRosPose(m); p.ok()) GS_FUZZ_CHECK(!validatePose(*p, "pose"));
      break;
    }
    case 3: {
      String m;
      if (!roundTrip(data, size, &m)) break;
      if (auto r = fromRosStatus(m); r.ok()) {
        GS_FUZZ_CHECK(r->plan_stamp_ns >= 0 && r->distance_flown_m >= 0);
        Result<UavReport> again = fromRosStatus(toRosStatus(*r));
        GS_FUZZ_CHECK(again.ok() && *again == *r);
      }
      break;
    }
    case 4: {
      Path m;
      if (!roundTrip(data, size, &m)) break;
      if (auto p = fromRosPath(m, 0, 1); p.ok()) {
        GS_FUZZ_CHECK(!validate(*p));
        GS_FUZZ_CHECK(p->waypoints.size() == m.poses.size());
      }
      break;
    }
    case 5: {
      Clock m;
      roundTrip(data, size, &m);
      break;
    }
    case 6: {
      TFMessage m;
      roundTrip(data, size, &m);
      break;
    }
    default: {
      MarkerArray m;
      roundTrip(data, size, &m);
      break;
    }
  }
  return 0;
}
