#pragma once
// UavClient: what uav-sim does in flight. It joins the DDS domain, registers with the station
// (UavHello with its camera), sweeps its yaw at the start taking captures, then follows the
// newest PathAssignment, uploading every capture as a DepthFrame and reporting its state.
// It never links the planner or the map: it knows only what a real UAV would.
//
// Clock: every ClockTick moves the UAV to the tick's sim time. Before simulating a step it
// waits until it holds the plan the tick names for it, and it acknowledges each step with
// StepDone (its newest frame seq and end-of-step state), so a lockstep run does not depend
// on network timing.

#include <cstdint>
#include <filesystem>
#include <string>

#include "gs/protocol/dds.h"
#include "gs/protocol/scenario.h"
#include "gs/sim/frames.h"

namespace gs::sim {

struct UavClientConfig {
  uint32_t id = 0;
  protocol::Scenario scenario;
  UavPose start;
  uint64_t seed = 1;
  protocol::DdsConfig dds;
  std::string scene_dir;   // where relative scene meshes are looked for
  int sweep_captures = 6;  // captures of the initial 360 deg yaw sweep (0 = none)
  int camera_threads = 1;
  double plan_wait_s = 60.0;         // wall seconds to wait for a plan a tick names
  double station_timeout_s = 120.0;  // wall seconds without a tick before giving up
  // Where this UAV keeps its pose and distance (uav_state_file.h); empty = none. If the file
  // exists at start, the UAV resumes from it instead of `start`.
  std::filesystem::path state_file;
  // ROS 2 on the wire (issue 24): only ROS 2 topics (protocol/ros2/convert.h), under this
  // prefix, following the station's rt/clock. Free-running only; no crash-recovery resend.
  bool ros2 = false;
  std::string ros2_ns;
};

class UavClient {
 public:
  explicit UavClient(UavClientConfig config) : config_(std::move(config)) {}

  // Flies until the station reports the mission complete (returns 0) or aborted (1); other
  // failures (scene, DDS, station silent) return 2 with a message on the log.
  int run();

 private:
  int runRos2();  // uav_client_ros2.cpp
  UavClientConfig config_;
};

}  // namespace gs::sim
