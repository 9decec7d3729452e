# gs_mapping: TSDF map, ISEs, collision field, mesher and exports (no UAV / network knowledge).
gs_add_library(gs_mapping
  SOURCES
    src/collision_map.cc
    src/frame_validation.cc
    src/hit_layer.cc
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
# The per-pixel and per-voxel loops (and the whole-image depth checks of frame_validation.cc)
# rely on if-conversion, which GCC only does for float compares when they may not trap, and
# sqrt without errno; nothing here uses FP exceptions or errno (no sqrt of a negative). Results
# are unchanged. No FMA contraction either, so that the AVX2 / AVX-512 clones of the projective
# loops compute exactly what the SSE2 build does.
set_source_files_properties(src/tsdf_integrator.cc src/frame_validation.cc PROPERTIES COMPILE_OPTIONS
                            "$<$<CXX_COMPILER_ID:GNU,Clang>:-fno-trapping-math>")
set_source_files_properties(src/projective_integration.cc PROPERTIES COMPILE_OPTIONS
                            "$<$<CXX_COMPILER_ID:GNU,Clang>:-fno-trapping-math;-fno-math-errno;-ffp-contract=off>")
