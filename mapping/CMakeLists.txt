# gs_mapping: TSDF map, ISEs, collision field, mesher and exports (no UAV / network knowledge).
gs_add_library(gs_mapping
  SOURCES
    src/collision_map.cc
    src/ise.cc
    src/mapper.cc
    src/marching_cubes_table.cc
    src/mesh_layer.cc
    src/projective_integration.cc
    src/ray_cast.cc
    src/serialization.cc
    src/tsdf_integrator.cc
    src/tsdf_layer.cc
  PUBLIC_LIBS Eigen3::Eigen Threads::Threads
  PRIVATE_LIBS gs_octomap)
