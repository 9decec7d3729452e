gs_add_benchmark(bench_tsp SOURCES bench_tsp.cpp LIBS gs_planner)
gs_add_benchmark(bench_allocation SOURCES bench_allocation.cpp LIBS gs_planner)
