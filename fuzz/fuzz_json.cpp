// libFuzzer harness: the REST JSON codecs of every protocol message type.
// Input: one byte choosing the type (mod 10), then the JSON text. A document that decodes and
// validates must encode, decode again (as a json value and as text) and validate again, to the
// same JSON.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.h"
#include "gs/protocol/json.h"
#include "gs/protocol/validation.h"

namespace {

using namespace gs::protocol;

Status check(const Pose& m) { return validatePose(m, "pose"); }
Status check(const CameraModel& m) { return validateCamera(m); }
Status check(const Waypoint&) { return std::nullopt; }
template <typename T>
Status check(const T& m) {
  return validate(m);
}

template <typename T>
void roundTrip(std::string_view text) {
  Result<T> first = fromJsonText<T>(text);
  if (!first.ok()) {
    GS_FUZZ_CHECK(!first.error().reason.empty());
    return;
  }
  if (check(*first)) return;  // decodes but is refused: fine, nothing more to hold
  const nlohmann::json encoded = toJson(*first);
  Result<T> again = fromJson<T>(encoded);
  GS_FUZZ_CHECK(again.ok());
  GS_FUZZ_CHECK(!check(*again));
  GS_FUZZ_CHECK(toJson(*again) == encoded);
  Result<T> from_text = fromJsonText<T>(encoded.dump());
  GS_FUZZ_CHECK(from_text.ok());
  GS_FUZZ_CHECK(toJson(*from_text) == encoded);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 12) {
    case 0:
      roundTrip<Pose>(text);
      break;
    case 1:
      roundTrip<CameraModel>(text);
      break;
    case 2:
      roundTrip<UavHello>(text);
      break;
    case 3:
      roundTrip<DepthFrame>(text);
      break;
    case 4:
      roundTrip<UavState>(text);
      break;
    case 5:
      roundTrip<Waypoint>(text);
      break;
    case 6:
      roundTrip<PathAssignment>(text);
      break;
    case 7:
      roundTrip<MissionState>(text);
      break;
    case 8:
      roundTrip<ClockTick>(text);
      break;
    case 9:
      roundTrip<StepDone>(text);
      break;
    case 10: {
      // The base64 depth codec on its own: what decodes re-encodes to the same samples.
      auto samples = base64DecodeU16(text);
      if (samples.ok()) GS_FUZZ_CHECK(base64DecodeU16(base64Encode(*samples)).value() == *samples);
      break;
    }
    default:
      (void)uavStatusFromString(text);
      (void)missionPhaseFromString(text);
      break;
  }
  return 0;
}
