gs_add_gtest(test_sim_mesh_io SOURCES test_mesh_io.cpp LIBS gs_sim)
gs_add_gtest(test_sim_scenes SOURCES test_scenes.cpp LIBS gs_sim)
gs_add_gtest(test_sim_raycast_scene SOURCES test_raycast_scene.cpp LIBS gs_sim)
gs_add_gtest(test_sim_depth_camera SOURCES test_depth_camera.cpp LIBS gs_sim)
gs_add_gtest(test_sim_kinematics SOURCES test_kinematics.cpp LIBS gs_sim)
gs_add_gtest(test_sim_scenario_files SOURCES test_scenario_files.cpp LIBS gs_sim)
gs_add_gtest(test_sim_eval SOURCES test_eval.cpp LIBS gs_sim_eval)
# Fallbacks for GS_SOURCE_DIR / GS_BIN_DIR: gtest_discover_tests currently passes only the first
# entry of the ENVIRONMENT list to each test.
target_compile_definitions(test_sim_scenario_files PRIVATE GS_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gs_add_gtest(test_sim_tools SOURCES test_tools.cpp LIBS gs_sim)
add_dependencies(test_sim_tools uav-sim gs-eval)
target_compile_definitions(test_sim_tools PRIVATE GS_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                  GS_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
gs_add_gtest(test_sim_ply_reader SOURCES test_ply_reader.cpp LIBS gs_sim)
gs_add_gtest(test_sim_uav_state_file SOURCES test_uav_state_file.cpp LIBS gs_sim)
