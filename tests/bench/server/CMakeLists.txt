# bench_frame_journal: the frame journal's cost (issue 22): append rate per fsync policy, bytes on
# disk per frame, and Mapper integration with and without journaling each frame (ratio in one
# run). Run by hand in Release; the journal goes to $GS_JOURNAL_BENCH_DIR (default: a
# directory under the working directory, so that fsync reaches a real disk, not a tmpfs).
gs_add_benchmark(bench_frame_journal SOURCES bench_frame_journal.cc LIBS gs_frame_journal gs_mapping)
target_include_directories(bench_frame_journal PRIVATE ${CMAKE_SOURCE_DIR}/tests/mapping)
