#pragma once
// What the HTTP front end needs from the mission. gsd's Mission implements it; keeping the
// REST layer behind this interface keeps routes, auth and error mapping free of mission logic.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gs::server {

// An error for a client: the HTTP status to answer with and what was wrong.
struct ApiError {
  int http_status = 400;
  std::string field;
  std::string reason;
};

// A depth frame uploaded over REST (the way in for tools without DDS). Raw bytes as received;
// the service decodes and validates them, and changes nothing when they are bad.
struct FrameUpload {
  int uav_id = -1;
  std::string meta_json;    // pose, sequence number, stamp (see openapi.json)
  std::string depth_bytes;  // 16-bit PNG, or raw little-endian uint16 of width*height
  bool depth_is_png = true;
};

class MissionService {
 public:
  virtual ~MissionService() = default;

  virtual nlohmann::json status() const = 0;
  virtual nlohmann::json uavs() const = 0;
  virtual std::optional<nlohmann::json> uav(int id) const = 0;
  virtual nlohmann::json ises() const = 0;
  virtual nlohmann::json viewpoints() const = 0;
  virtual nlohmann::json clusters() const = 0;
  virtual nlohmann::json plan() const = 0;
  virtual nlohmann::json metrics() const = 0;
  virtual std::string prometheusMetrics() const = 0;
  virtual std::string meshPly() const = 0;
  virtual std::string octomapBt() const = 0;
  virtual std::string mapSnapshot() const = 0;

  virtual std::optional<ApiError> startMission() = 0;
  virtual std::optional<ApiError> stopMission() = 0;
  // On success returns the frame's JSON summary (sequence, integrated blocks, ...).
  virtual std::optional<ApiError> submitFrame(const FrameUpload& frame,
                                              nlohmann::json* summary) = 0;
};

}  // namespace gs::server
