#pragma once
// JSON codecs for the REST side. Encoding cannot fail; decoding never throws and names the
// offending field. Decoding checks types and shapes only: call validate() afterwards.
// Depth pixels travel as base64 of little-endian uint16 ("depth_mm_b64"); a frame decoded
// without that key has an empty image (the REST route then fills it from a PNG body).

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "gs/protocol/messages.h"
#include "gs/protocol/result.h"

namespace gs::protocol {

nlohmann::json toJson(const Pose& m);
nlohmann::json toJson(const CameraModel& m);
nlohmann::json toJson(const UavHello& m);
nlohmann::json toJson(const DepthFrame& m, bool include_depth = true);
nlohmann::json toJson(const UavState& m);
nlohmann::json toJson(const Waypoint& m);
nlohmann::json toJson(const PathAssignment& m);
nlohmann::json toJson(const MissionState& m);
nlohmann::json toJson(const ClockTick& m);
nlohmann::json toJson(const StepDone& m);

// fromJson<T>(j) for every T above.
template <typename T>
Result<T> fromJson(const nlohmann::json& j);
template <>
Result<Pose> fromJson<Pose>(const nlohmann::json& j);
template <>
Result<CameraModel> fromJson<CameraModel>(const nlohmann::json& j);
template <>
Result<UavHello> fromJson<UavHello>(const nlohmann::json& j);
template <>
Result<DepthFrame> fromJson<DepthFrame>(const nlohmann::json& j);
template <>
Result<UavState> fromJson<UavState>(const nlohmann::json& j);
template <>
Result<Waypoint> fromJson<Waypoint>(const nlohmann::json& j);
template <>
Result<PathAssignment> fromJson<PathAssignment>(const nlohmann::json& j);
template <>
Result<MissionState> fromJson<MissionState>(const nlohmann::json& j);
template <>
Result<ClockTick> fromJson<ClockTick>(const nlohmann::json& j);
template <>
Result<StepDone> fromJson<StepDone>(const nlohmann::json& j);

// Parses text first (a malformed document is an error with an empty field name).
template <typename T>
Result<T> fromJsonText(std::string_view text) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return makeError("", "malformed JSON");
  return fromJson<T>(j);
}

Result<UavStatus> uavStatusFromString(std::string_view s);
Result<MissionPhase> missionPhaseFromString(std::string_view s);

std::string base64Encode(const std::vector<uint16_t>& samples);
Result<std::vector<uint16_t>> base64DecodeU16(std::string_view text);

}  // namespace gs::protocol
