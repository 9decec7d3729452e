# The test names keep their test_sim_ prefix from before these parts moved out of sim_clients/:
# scripts and CI select tests by name and label.
gs_add_gtest(test_sim_coverage_curve SOURCES test_coverage_curve.cpp LIBS gs_experiments)
gs_add_gtest(test_sim_path_clearance SOURCES test_path_clearance.cpp LIBS gs_experiments)
gs_add_gtest(test_sim_start_sampler SOURCES test_start_sampler.cpp LIBS gs_experiments)
target_compile_definitions(test_sim_start_sampler PRIVATE GS_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gs_add_gtest(test_sim_mission_safety SOURCES test_mission_safety.cpp LIBS gs_experiments)
