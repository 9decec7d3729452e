#pragma once
// `mission run`: one gsd and N uav-sim on a DDS domain and partition unique to the run, its
// progress shown until gsd ends, then the evaluation against the ground truth.

#include <cstdint>
#include <string>

namespace gs::experiments {

// The command line of `mission run` (README: Binaries).
struct RunOptions {
  std::string scenario_file, planner = "tsga", out_dir, scene_dir, http = "127.0.0.1:0";
  int uavs = 3;
  int domain = -1;  // DDS domain (ROS_DOMAIN_ID for ROS 2 tools); -1: random per run
  std::uint64_t seed = 1, start_set = 0;
  double timeout = 3600.0, linger = 0.0, step = 0.2, coverage_every = 0.0;
  bool no_eval = false, free_running = false, charge = false, no_security = false;
  bool ros2 = false;  // every UAV on the ROS 2 wire (implies free_running)
  // Keep OUT/journal and OUT/checkpoint, gsd's crash-recovery data, once the mission is over
  // (false: removed, they are what a resume needs, not a result; an S2 run journals ~2 GB).
  bool keep_journal = false;
  std::string security_dir;
};

// The exit code of `mission run` (README: 0 complete and safe, 1 a process did not start or
// no metrics, 2 bad arguments, 3 failed or not complete, 4 timeout, 5 unsafe).
int runMission(RunOptions opt);

}  // namespace gs::experiments
