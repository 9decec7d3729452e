# gs_mapping: TSDF map, ISEs, collision field, mesher and exports (no UAV / network knowledge).
gs_add_library(gs_mapping
  SOURCES
    src/tsdf_layer.cc
    src/tsdf_integrator.cc
  PUBLIC_LIBS Eigen3::Eigen Threads::Threads
  PRIVATE_LIBS gs_octomap)
