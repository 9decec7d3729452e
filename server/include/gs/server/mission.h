#pragma once
// Mission: the ground station's pipeline and state machine.
//
//   transport thread(s) ──onHello/onFrame/onState/onStepDone──▶ validate (protocol/)
//        frames ──▶ bounded queue ──▶ integration worker ──▶ Mapper (TSDF, ISEs, mesh, ESDF)
//   run() loop: clock tick ─▶ wait for the fleet's step ─▶ replanning policy ─▶ planner on the
//        settled map ─▶ PathAssignments through the FleetLink ─▶ next tick
//
// States: waiting (for the expected fleet, or mission/start) → running → complete (no
// reachable ISE left and every UAV idle) or aborted (stop, sim timeout, every UAV lost).
// Every input is validated before it touches state; bad input is logged naming the UAV and
// field and changes nothing.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <string>
#include <thread>
#include <vector>

#include "gs/mapping/mapper.h"
#include "gs/protocol/messages.h"
#include "gs/server/event_bus.h"
#include "gs/server/fleet_link.h"
#include "gs/server/fleet_separation.h"
#include "gs/server/mission_config.h"
#include "gs/server/mission_service.h"
#include "gs/server/thread_pool.h"
#include "gs/server/uav_registry.h"

namespace gs::planner {
class MissionPlanner;
struct FleetPlan;
}  // namespace gs::planner

namespace gs::server {

struct PathSample {
  uint32_t uav = 0;
  double t = 0, x = 0, y = 0, z = 0, yaw = 0;
};

// How the mission converges: one row every few sim seconds (timeline.csv).
struct TimelineSample {
  double t = 0;
  size_t ises = 0, ises_unreachable = 0;
  uint64_t frames = 0, replans = 0;
  double path_length_m = 0;
};

class Mission : public MissionService {
 public:
  Mission(MissionConfig config, EventBus* events);
  ~Mission() override;
  Mission(const Mission&) = delete;
  Mission& operator=(const Mission&) = delete;

  void setFleetLink(FleetLink* link) { link_ = link; }
  const MissionConfig& config() const { return config_; }

  // ---- inputs from the transport (any thread) ----
  void onHello(const protocol::UavHello& hello);
  // Validates and queues for integration; the error says why a frame was refused or dropped.
  protocol::Status onFrame(protocol::DepthFrame frame);
  void onState(const protocol::UavState& state);
  void onStepDone(const protocol::StepDone& done);
  void onUavGone(uint32_t uav_id);
  void onRejected(const std::string& topic, const protocol::Error& error);

  // Drives the mission to its end (blocking) and writes the outputs; returns the final phase.
  protocol::MissionPhase run();
  void requestStop(const std::string& reason);
  protocol::MissionPhase phase() const;

  // ---- MissionService (REST) ----
  nlohmann::json status() const override;
  nlohmann::json uavs() const override;
  std::optional<nlohmann::json> uav(int id) const override;
  nlohmann::json ises() const override;
  nlohmann::json viewpoints() const override;
  nlohmann::json clusters() const override;
  nlohmann::json plan() const override;
  nlohmann::json metrics() const override;
  std::string prometheusMetrics() const override;
  std::string meshPly() const override;
  std::string octomapBt() const override;
  std::string mapSnapshot() const override;
  std::optional<ApiError> startMission() override;
  std::optional<ApiError> stopMission() override;
  std::optional<ApiError> submitFrame(const FrameUpload& frame, nlohmann::json* summary) override;

  // Writes mesh.ply, metrics.json, paths.csv and map.gsmap to `dir`.
  protocol::Status writeOutputs(const std::filesystem::path& dir) const;

 private:
  struct QueuedFrame {
    protocol::DepthFrame frame;
    protocol::CameraModel camera;
  };
  struct Stats {
    uint64_t frames_received = 0, frames_integrated = 0, frames_dropped = 0, frames_rejected = 0;
    uint64_t replans = 0;
    std::vector<double> planning_ms;
    std::vector<double> integration_ms;
  };

  void integrationWorker();
  void setPhase(protocol::MissionPhase phase, const std::string& reason);
  bool waitForFleet();
  // Ends the mission (aborted) on a stop request, a lost fleet or the sim-time limit.
  bool abortIfOverLocked();
  // Marks a UAV lost, announces the clusters it held and returns them to the pool.
  void markLostLocked(uint32_t uav_id, const std::string& why);
  void runLockstep();
  void runFreeRunning();
  // Waits until every active UAV acknowledged `step` and its frames are integrated; marks
  // UAVs silent for longer than lost_timeout_s as lost.
  void waitForStep(uint64_t step);
  void waitForIntegrationIdle();
  // Lockstep: frames wait in held_frames_ until their step is complete.
  void releaseHeldFrames();
  // Replanning policy + planner; returns true when the mission is complete.
  bool planStep(double sim_time_s);
  void publishPlans(const planner::FleetPlan& plan);
  void recordSamples(double sim_time_s);
  void publishMissionState();
  void maybeWriteMeshSnapshot();
  nlohmann::json metricsLocked() const;

  MissionConfig config_;
  EventBus* events_;
  FleetLink* link_ = nullptr;
  std::chrono::steady_clock::time_point wall_start_;

  // Fleet, phase and bookkeeping.
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  UavRegistry registry_;
  protocol::MissionPhase phase_ = protocol::MissionPhase::kWaiting;
  std::string end_reason_;
  bool start_requested_ = false;
  bool stop_requested_ = false;
  double sim_time_s_ = 0.0;
  double completion_time_s_ = -1.0;
  double next_mesh_snapshot_s_ = 0.0;
  uint64_t step_ = 0;
  uint64_t next_plan_id_ = 1;
  Stats stats_;
  std::vector<PathSample> samples_;
  std::vector<TimelineSample> timeline_;
  std::map<uint32_t, std::chrono::steady_clock::time_point> last_heard_;
  std::map<uint32_t, uint64_t> last_seq_seen_;  // accepted or rejected, for step sync

  // The map: written by the integration worker, read by planner and queries.
  mutable std::shared_mutex map_mutex_;
  std::unique_ptr<mapping::Mapper> mapper_;

  mutable std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<QueuedFrame> queue_;
  std::deque<QueuedFrame> held_frames_;
  bool hold_frames_ = false;
  bool integrating_ = false;
  std::vector<mapping::BlockIndex> changed_since_plan_;  // guarded by map_mutex_
  bool shutdown_ = false;
  std::thread worker_;

  std::unique_ptr<ThreadPool> pool_;
  std::unique_ptr<planner::MissionPlanner> planner_;
  std::unique_ptr<FleetSeparation> separation_;  // guarded by mutex_
  nlohmann::json last_round_json_ = nlohmann::json::object();
  nlohmann::json plan_json_ = nlohmann::json::object();
  size_t ises_unreachable_ = 0;
  size_t ises_reachable_ = 0;
};

}  // namespace gs::server
