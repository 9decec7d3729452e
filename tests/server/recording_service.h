#pragma once
// A MissionService that records what the REST layer asked of it, for tests that should see
// only HTTP behaviour (routes, auth, limits) and none of the mission's.

#include <atomic>

#include "gs/server/mission_service.h"

namespace gs::server::testing {

class RecordingService : public MissionService {
 public:
  nlohmann::json status() const override { return {{"state", started ? "running" : "waiting"}}; }
  nlohmann::json uavs() const override { return nlohmann::json::array({{{"id", 1}}}); }
  std::optional<nlohmann::json> uav(int id) const override {
    if (id != 1) return std::nullopt;
    return nlohmann::json{{"id", 1}};
  }
  nlohmann::json ises() const override { return nlohmann::json::array(); }
  nlohmann::json viewpoints() const override { return nlohmann::json::array(); }
  nlohmann::json clusters() const override { return nlohmann::json::object(); }
  nlohmann::json plan() const override { return nlohmann::json::object(); }
  nlohmann::json metrics() const override { return {{"frames", frames.load()}}; }
  std::string prometheusMetrics() const override { return "gs_frames_total 0\n"; }
  std::string meshPly() const override { return "ply\n"; }
  std::string octomapBt() const override { return "bt"; }
  std::string mapSnapshot() const override { return "snap"; }
  std::optional<ApiError> startMission() override {
    started = true;
    ++starts;
    return std::nullopt;
  }
  std::optional<ApiError> stopMission() override {
    started = false;
    return std::nullopt;
  }
  // UAV 1 has a 10 x 5 camera (raw uploads are 100 bytes).
  std::optional<ApiError> uploadCamera(int id, protocol::CameraModel* camera) const override {
    if (id != 1) return ApiError{404, "id", "no UAV"};
    camera->width = 10;
    camera->height = 5;
    camera->fx = camera->fy = 5;
    camera->cx = 5;
    camera->cy = 2.5;
    return std::nullopt;
  }
  std::optional<ApiError> submitFrame(protocol::DepthFrame f, nlohmann::json* summary) override {
    ++frames;
    *summary = {{"seq", f.seq}, {"pixels", f.image.depth_mm.size()}};
    return std::nullopt;
  }
  std::atomic<bool> started{false};
  std::atomic<int> starts{0};
  std::atomic<int> frames{0};
};

}  // namespace gs::server::testing
