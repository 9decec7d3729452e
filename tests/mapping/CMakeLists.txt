gs_add_gtest(test_tsdf_integrator SOURCES test_tsdf_integrator.cc LIBS gs_mapping)
gs_add_gtest(test_ise SOURCES test_ise.cc LIBS gs_mapping)
gs_add_gtest(test_collision_map SOURCES test_collision_map.cc LIBS gs_mapping)
gs_add_gtest(test_ray_cast SOURCES test_ray_cast.cc LIBS gs_mapping)
