gs_add_gtest(test_tsdf_integrator SOURCES test_tsdf_integrator.cc LIBS gs_mapping)
# The ray-cast pixel kernels (SSE2, AVX-512) against the scalar path, bit for bit.
gs_add_gtest(test_integrator_pixels SOURCES test_integrator_pixels.cc LIBS gs_mapping)
# The SSE2 / AVX2 / AVX-512 builds of the projective loops against each other, bit for bit.
gs_add_gtest(test_projective_integration SOURCES test_projective_integration.cc LIBS gs_mapping)
gs_add_gtest(test_ise SOURCES test_ise.cc LIBS gs_mapping)
gs_add_gtest(test_collision_map SOURCES test_collision_map.cc LIBS gs_mapping)
gs_add_gtest(test_hit_layer SOURCES test_hit_layer.cc LIBS gs_mapping)
gs_add_gtest(test_ray_cast SOURCES test_ray_cast.cc LIBS gs_mapping)
gs_add_gtest(test_mesh_layer SOURCES test_mesh_layer.cc LIBS gs_mapping assimp::assimp)
gs_add_gtest(test_serialization SOURCES test_serialization.cc LIBS gs_mapping gs_octomap)
gs_add_gtest(test_mapper SOURCES test_mapper.cc LIBS gs_mapping)
# The power plant's thin post with the simulator's camera (skips without ../shared/scenes).
gs_add_gtest(test_plant_thin_structures SOURCES test_plant_thin_structures.cc
             LIBS gs_mapping gs_sim gs_map_config)
target_compile_definitions(test_plant_thin_structures PRIVATE GS_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
