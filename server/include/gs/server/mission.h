#pragma once

#include <chrono>
// Mission: the ground station's mission, a thin facade over the parts that each do one job
// (DESIGN.md "Inside the station"):
//
//   transport ──onHello/onState/onStepDone──▶ FleetRegistry (who is who, loss)
//             ──onFrame──▶ FleetRegistry (check) ──▶ MapPipeline (queue, worker, Mapper)
//   run(): MissionClock (phases, ticks, outcome) ─ each tick ─▶ MapPipeline settles,
//          PlanningStep plans on the map and sends deconflicted plans through the FleetLink,
//          MissionView records the history
//   REST / SSE / Prometheus ──▶ MissionView (read-only), MissionClock (start/stop)
//
// States: waiting (for the expected fleet, or mission/start) → running → complete (no
// reachable ISE left and every UAV idle) or aborted (stop, sim timeout, every UAV lost).
// Every input is validated before it touches state; bad input is logged naming the UAV and
// field and changes nothing.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "gs/protocol/dds.h"
#include "gs/protocol/messages.h"
#include "gs/server/event_bus.h"
#include "gs/server/fleet_link.h"
#include "gs/server/fleet_registry.h"
#include "gs/server/frame_journal.h"
#include "gs/server/map_pipeline.h"
#include "gs/server/mission_clock.h"
#include "gs/server/mission_config.h"
#include "gs/server/mission_service.h"
#include "gs/server/mission_view.h"
#include "gs/server/planning_step.h"

namespace gs::server {

class Mission : public MissionService {
 public:
  Mission(MissionConfig config, EventBus* events);
  ~Mission() override;
  Mission(const Mission&) = delete;
  Mission& operator=(const Mission&) = delete;

  void setFleetLink(FleetLink* link);
  // Opens the frame journal under out_dir (if configured) and, when resuming, rebuilds the map
  // from it and restores the clock from out_dir/checkpoint.json. Call before frames flow.
  protocol::Status openJournal();
  const MissionConfig& config() const { return config_; }
  const MissionView& view() const { return view_; }

  // ---- inputs from the transport (any thread) ----
  // `sender` names who wrote the input (the DDS participant; empty when the transport has no
  // such identity): FleetRegistry binds each UAV id to the sender of its hello.
  void onHello(const protocol::UavHello& hello, const std::string& sender = "");
  // A DDS frame by its header, before its image is copied (FleetRegistry::precheckFrame).
  protocol::Status precheckFrame(const protocol::FrameHeader& header) {
    return fleet_.precheckFrame(header);
  }
  // Validates and queues for integration; the error says why a frame was refused or dropped.
  protocol::Status onFrame(protocol::DepthFrame frame, const std::string& sender = "");
  void onState(const protocol::UavState& state, const std::string& sender = "");
  void onStepDone(const protocol::StepDone& done, const std::string& sender = "");
  void onUavGone(uint32_t uav_id);
  void onRejected(const std::string& topic, const protocol::Error& error);

  // Drives the mission to its end (blocking) and writes the outputs; returns the final phase.
  protocol::MissionPhase run();
  void requestStop(const std::string& reason) { clock_.requestStop(reason); }
  protocol::MissionPhase phase() const { return clock_.phase(); }

  // ---- MissionService (REST) ----
  nlohmann::json status() const override { return view_.status(); }
  nlohmann::json uavs() const override { return view_.uavs(); }
  std::optional<nlohmann::json> uav(int id) const override { return view_.uav(id); }
  nlohmann::json ises() const override { return view_.ises(); }
  nlohmann::json viewpoints() const override { return view_.viewpoints(); }
  nlohmann::json clusters() const override { return view_.clusters(); }
  nlohmann::json plan() const override { return view_.plan(); }
  nlohmann::json metrics() const override { return view_.metrics(); }
  std::string prometheusMetrics() const override { return view_.prometheusMetrics(); }
  std::string meshPly() const override { return view_.meshPly(); }
  std::string octomapBt() const override { return view_.octomapBt(); }
  std::string mapSnapshot() const override { return view_.mapSnapshot(); }
  std::optional<ApiError> startMission() override { return clock_.requestStart(); }
  std::optional<ApiError> stopMission() override;
  std::optional<ApiError> uploadCamera(int uav_id, protocol::CameraModel* camera) const override;
  std::optional<ApiError> submitFrame(protocol::DepthFrame frame, nlohmann::json* summary) override;

  // Writes mesh.ply, metrics.json, paths.csv, timeline.csv, map.gsmap and (with_octomap)
  // map.bt to `dir`.
  protocol::Status writeOutputs(const std::filesystem::path& dir, bool with_octomap = true,
                                const std::filesystem::path& map_file = {}) const {
    return view_.writeOutputs(dir, with_octomap, map_file);
  }

 private:
  // The mission state to the fleet (DDS) and the dashboard (SSE), and a timeline row.
  void publishMissionState();
  // checkpoint.json (clock, journal position) and, with_map, a map checkpoint it points to
  // (TSDF + hit evidence under OUT/checkpoint/) plus refreshed outputs.
  void writeCheckpoint(bool with_map);
  // Resume: the map from the last map checkpoint, then the journal after it (or all of it).
  protocol::Status restoreMap(const nlohmann::json& checkpoint);
  // Resume: the counters metrics.json reports (replans, planning times, frames dropped and
  // refused) as they were at the checkpoint; entries of the wrong type are skipped.
  void restoreCounters(const nlohmann::json& checkpoint);

  MissionConfig config_;
  EventBus* events_;
  FleetLink* link_ = nullptr;

  // Declared in dependency order: each part may point at the ones above it.
  std::unique_ptr<FrameJournal> journal_;
  nlohmann::json map_checkpoint_;     // what checkpoint.json says of the last map checkpoint
  nlohmann::json planner_memory_;     // the planner's memory at that checkpoint
  double next_map_checkpoint_s_ = 0;  // sim time
  // When the station started (construction): a resumed mission logs how long until its first
  // plan, the time a crash costs the fleet (issue 22: <= 5 s on an S1-sized map).
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  bool first_plan_logged_ = false;
  FleetRegistry fleet_;
  MapPipeline map_;
  PlanningStep planning_;
  MissionClock clock_;
  MissionView view_;
};

}  // namespace gs::server
