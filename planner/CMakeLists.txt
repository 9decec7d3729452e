# gs_planner: next-best-view planning, called with a map snapshot; no I/O, no threads of its own.
# Add new sources to this list.
set(GS_PLANNER_SOURCES
  src/map_view.cpp
  src/roadmap/lazy_prm_star_graph.cpp
  src/roadmap/roadmap.cpp
  src/roadmap/roadmap_search.cpp
  src/viewpoints/viewpoints.cpp
  src/gain/gain.cpp
  src/clustering/clustering.cpp
  src/round.cpp
  src/round_cache.cpp
  src/mission_planner.cpp
  src/keep_out.cpp
  src/mission_planner_config.cpp
  src/intra_paths.cpp
  src/tsp/local_search.cpp
  src/tsp/atsp.cpp
  src/tsp/tsplib.cpp
  src/allocation/cluster_graph.cpp
  src/allocation/allocator.cpp
  src/allocation/tsga_allocator.cpp
  src/allocation/nnb_allocator.cpp
  src/allocation/replan_policy.cpp
  src/separation/separation.cpp
  src/exploration/frontiers.cpp
)

gs_add_library(gs_planner SOURCES ${GS_PLANNER_SOURCES}
  PUBLIC_LIBS gs_mapping gs_ompl Eigen3::Eigen)

gs_add_executable(gs-tsp SOURCES tools/gs_tsp.cpp LIBS gs_planner CLI11::CLI11)

