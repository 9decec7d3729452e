gs_add_benchmark(bench_tsp SOURCES bench_tsp.cpp tsplib_gaps.cpp LIBS gs_planner)
gs_add_benchmark(bench_allocation SOURCES bench_allocation.cpp LIBS gs_planner)
gs_add_benchmark(bench_round SOURCES bench_round.cpp LIBS gs_planner)
target_include_directories(bench_round PRIVATE ${CMAKE_SOURCE_DIR}/tests/mapping)
