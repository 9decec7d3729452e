#pragma once
// DdsBridge: gsd's DDS endpoints. Reads hellos, frames, states and step acks on a thread of its
// own and hands them (decoded and validated by protocol/) to the Mission; sends plans, clock
// ticks and the mission state for it.

#include <atomic>
#include <memory>
#include <thread>

#include "gs/protocol/dds.h"
#include "gs/server/fleet_link.h"
#include "gs/server/mission.h"

namespace gs::server {

class DdsBridge : public FleetLink {
 public:
  static protocol::Result<std::unique_ptr<DdsBridge>> create(const protocol::DdsConfig& config,
                                                             Mission* mission);
  ~DdsBridge() override;

  void start();
  void stop();
  // The participant the bridge speaks on (network, domain, DDS Security): the ROS 2 endpoints
  // (ros2_bridge.h) use it too.
  std::shared_ptr<protocol::Participant> participant() const;

  protocol::Status sendPlan(const protocol::PathAssignment& plan) override;
  protocol::Status sendTick(const protocol::ClockTick& tick) override;
  protocol::Status sendMissionState(const protocol::MissionState& state) override;

 private:
  struct Endpoints;
  DdsBridge(Mission* mission, std::unique_ptr<Endpoints> endpoints);
  void readLoop();

  Mission* mission_;
  std::unique_ptr<Endpoints> ep_;
  std::thread thread_;
  std::atomic<bool> running_{false};
};

}  // namespace gs::server
