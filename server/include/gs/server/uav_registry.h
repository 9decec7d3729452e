#pragma once
// The station's view of its fleet: who registered with which camera, their last reported
// state, the plan each was sent, and who is lost. Single-threaded: FleetRegistry guards it.

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gs/protocol/messages.h"
#include "gs/protocol/result.h"
#include "gs/protocol/validation.h"

namespace gs::server {

struct UavRecord {
  uint32_t id = 0;
  // Who speaks for this id: the DDS participant (GUID) of its hello; empty = not bound (REST
  // tools, tests). Inputs for the id from another participant are refused.
  std::string identity;
  protocol::CameraModel camera;
  protocol::UavState state;  // last valid state received
  bool state_received = false;
  bool lost = false;
  uint32_t registrations = 0;  // > 1 after coming back from lost
  uint64_t frames = 0;         // integrated
  uint64_t frames_rejected = 0;
  uint64_t plan_id = 0;  // newest plan sent
  std::vector<protocol::Waypoint> plan;
  std::vector<int> clusters;                    // cluster ids of the current plan
  std::vector<Eigen::Vector3i> scheduled_ises;  // voxels the current plan should see
  uint64_t frames_at_plan = 0;                  // mission frames integrated when the plan was made
  uint64_t last_step_done = 0;
  uint64_t last_frame_seq_announced = 0;
  uint64_t last_frame_seq_seen = 0;  // newest frame sequence offered, accepted or not (step sync)
  // Admitted into a running (or resumed) mission: the frames it numbered before were sent to
  // no one here, so its first step ack sets the step-sync baseline.
  bool sync_baseline_pending = false;
  std::chrono::steady_clock::time_point last_heard{};  // wall clock of the newest valid input
};

class UavRegistry {
 public:
  explicit UavRegistry(protocol::ValidationLimits limits = {}) : limits_(limits) {}

  // Validates the hello (including the protocol version) and registers the UAV, or brings a
  // lost one back. A UAV re-registering with another camera model is refused.
  protocol::Status registerUav(const protocol::UavHello& hello);

  // Frames: validated against the UAV's registered camera and its sequence numbers.
  protocol::Status acceptFrame(const protocol::DepthFrame& frame);
  protocol::Status updateState(const protocol::UavState& state);

  void markLost(uint32_t id);
  // Liveliness regained: the same process speaks again after being declared lost.
  void readmit(uint32_t id);

  UavRecord* find(uint32_t id);
  const UavRecord* find(uint32_t id) const;
  std::vector<uint32_t> activeIds() const;  // registered and not lost, ascending
  // Distance each registered UAV (lost ones included) reported flown, by id.
  std::map<uint32_t, double> distancesFlown() const;
  size_t registeredCount() const { return uavs_.size(); }
  size_t activeCount() const { return activeIds().size(); }

  nlohmann::json toJson(const UavRecord& r) const;
  nlohmann::json toJson() const;

 private:
  protocol::ValidationLimits limits_;
  std::map<uint32_t, UavRecord> uavs_;
  protocol::SequenceTracker sequences_;
};

}  // namespace gs::server
