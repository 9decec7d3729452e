gs_add_benchmark(bench_protocol SOURCES bench_protocol.cpp LIBS gs_protocol_internal)
# A timed CLI, not Google Benchmark: station and UAV are two processes (one security
# configuration per process in Cyclone).
add_executable(bench_dds_security bench_dds_security.cpp)
target_link_libraries(bench_dds_security PRIVATE gs_protocol)
