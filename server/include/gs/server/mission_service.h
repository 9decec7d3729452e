#pragma once
// What the HTTP front end needs from the mission. gsd's Mission implements it; keeping the
// REST layer behind this interface keeps routes, auth and error mapping free of mission logic.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gs/protocol/messages.h"

namespace gs::server {

// An error for a client: the HTTP status to answer with and what was wrong.
struct ApiError {
  int http_status = 400;
  std::string field;
  std::string reason;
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
  // The camera a REST upload for `uav_id` must match (404 unknown, 409 lost).
  virtual std::optional<ApiError> uploadCamera(int uav_id, protocol::CameraModel* camera) const = 0;
  // A decoded, validated frame (frame_upload.h); on success its JSON summary.
  virtual std::optional<ApiError> submitFrame(protocol::DepthFrame frame,
                                              nlohmann::json* summary) = 0;
};

}  // namespace gs::server
