gs_add_benchmark(bench_sim_clients SOURCES bench_sim_clients.cpp LIBS gs_sim_eval)
target_compile_definitions(bench_sim_clients PRIVATE GS_BENCH_SCENE_DIR="${GS_SCENE_DIR}")
