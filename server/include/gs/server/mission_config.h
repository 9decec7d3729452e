#pragma once
// Everything gsd needs to run one mission: the scenario (map, camera, UAV and planner
// parameters) plus how this run is driven (fleet size, clock mode, seed, outputs).

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "gs/protocol/scenario.h"

namespace gs::server {

enum class ClockMode {
  kLockstep,    // the station steps the sim clock; a run is reproducible from its seed
  kFreeRunning  // sim time follows the wall clock times time_scale
};

struct MissionConfig {
  protocol::Scenario scenario;
  int expected_uavs = 1;         // the mission starts when this many have registered
  std::string planner = "tsga";  // tsga | nnb
  uint64_t seed = 1;
  ClockMode clock = ClockMode::kLockstep;
  double step_s = 0.2;                // sim seconds per lockstep tick
  double time_scale = 10.0;           // free-running: sim seconds per wall second
  bool charge_planning_time = false;  // UAVs hover (sim time passes) while the station plans
  double lost_timeout_s = 10.0;       // lockstep: wall seconds a UAV may hold up a step
  double rejoin_timeout_s = 30.0;     // wall seconds with no live UAV before "fleet lost"
  double start_timeout_s = 120.0;     // wall seconds waiting for the fleet before aborting
  size_t frame_queue = 64;            // frames waiting for integration; beyond: dropped
  int integration_threads = 2;
  int planner_threads = 2;
  std::filesystem::path out_dir;  // outputs written on completion; empty = none
  // Crash safety (issue 22): accepted frames journaled under out_dir/journal, the clock
  // checkpointed to out_dir/checkpoint.json; `resume` continues a mission from them.
  bool journal = true;
  int journal_fsync = 2;  // 0 never (survives kill -9, not power loss), 1 every frame, 2 group
  bool resume = false;
  // Every this many sim seconds the map (TSDF + hit evidence) is checkpointed beside the
  // journal and the outputs are refreshed, so a resume replays only the journal after it and a
  // crash still leaves results; 0 = never (a resume then replays the whole journal).
  double checkpoint_every_s = 60.0;
  // Every this many sim seconds, the mesh so far goes to out_dir/meshes/mesh_tNNNNNN.ply
  // (coverage against time, evaluated after the mission); 0 = never.
  double mesh_every_s = 0.0;
  // DDS Security (issue 23): uav_id -> the GUID prefix (12 hex digits) of the participant
  // authenticated with that UAV's certificate (protocol::fleetGuidPrefixes); a hello for an id
  // from any other participant is refused. Empty: ids are bound to whoever said hello first.
  std::map<uint32_t, std::string> fleet_identities;
};

}  // namespace gs::server
