# What measures the system from outside: `mission run` / `mission sweep` and the known-map
# oracle. It may use every module; no module uses it (gsd, uav-sim and the planner must run
# without it).
gs_add_library(gs_experiments
  SOURCES
    src/coverage_curve.cpp
    src/path_clearance.cpp
    src/start_sampler.cpp
    src/mission_safety.cpp
  PUBLIC_LIBS gs_sim gs_protocol Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_LIBS yaml-cpp)

gs_add_executable(mission SOURCES tools/mission_main.cpp tools/mission_run.cpp tools/mission_eval.cpp
    tools/mission_processes.cpp tools/mission_sweep.cpp
    tools/mission_sweep_tables.cpp
  LIBS gs_experiments gs_sim_eval CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::HTTPLIB)

# The known-map oracle: scene loading, ray casting and the depth camera from the simulation
# and, to fly its viewpoints (--fly), the station's map config, next to the planner's TSP
# solver.
gs_add_executable(gs-oracle SOURCES tools/gs_oracle.cpp
  LIBS gs_planner gs_sim_eval gs_map_config CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
