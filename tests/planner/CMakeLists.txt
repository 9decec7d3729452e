gs_add_gtest(test_local_search SOURCES test_local_search.cpp LIBS gs_planner)
gs_add_gtest(test_atsp SOURCES test_atsp.cpp LIBS gs_planner)
gs_add_gtest(test_roadmap SOURCES test_roadmap.cpp LIBS gs_planner)
gs_add_gtest(test_tsplib SOURCES test_tsplib.cpp LIBS gs_planner)
