#pragma once
// The mission's way out to the UAVs. gsd implements it over DDS (DdsBridge); the mission
// never sees the transport.

#include "gs/protocol/messages.h"
#include "gs/protocol/result.h"

namespace gs::server {

class FleetLink {
 public:
  virtual ~FleetLink() = default;
  virtual protocol::Status sendPlan(const protocol::PathAssignment& plan) = 0;
  virtual protocol::Status sendTick(const protocol::ClockTick& tick) = 0;
  virtual protocol::Status sendMissionState(const protocol::MissionState& state) = 0;
};

}  // namespace gs::server
