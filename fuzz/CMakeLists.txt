# libFuzzer harnesses (GS_FUZZ=ON, clang): one per decoder, each linked with -fsanitize=fuzzer.
# Seed corpora are in fuzz/corpus/<harness name without fuzz_>; scripts/fuzz.sh builds and
# runs them. Decoders whose library would drag in heavy dependencies (OMPL for the planner,
# Embree/Assimp for the simulator, the whole station for frame uploads) are compiled here from
# their own source files instead.
set(GS_FUZZ_TARGETS "")

function(gs_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  gs_set_warnings(${name})
  set(GS_FUZZ_TARGETS ${GS_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

gs_add_fuzzer(fuzz_json LIBS gs_protocol)
gs_add_fuzzer(fuzz_scenario LIBS gs_protocol)
gs_add_fuzzer(fuzz_dds_sample LIBS gs_protocol_internal)
gs_add_fuzzer(fuzz_ros2 LIBS gs_protocol)
gs_add_fuzzer(fuzz_map_snapshot LIBS gs_mapping)
gs_add_fuzzer(fuzz_ply
  SOURCES ${CMAKE_SOURCE_DIR}/sim_clients/src/ply_reader.cpp
          ${CMAKE_SOURCE_DIR}/sim_clients/src/triangle_mesh.cpp
  LIBS gs_protocol Eigen3::Eigen)
target_include_directories(fuzz_ply PRIVATE ${CMAKE_SOURCE_DIR}/sim_clients/include)
gs_add_fuzzer(fuzz_tsplib
  SOURCES ${CMAKE_SOURCE_DIR}/planner/src/tsp/tsplib.cpp
          ${CMAKE_SOURCE_DIR}/planner/src/tsp/local_search.cpp)
target_include_directories(fuzz_tsplib PRIVATE ${CMAKE_SOURCE_DIR}/planner/include)
gs_add_fuzzer(fuzz_frame_upload
  SOURCES ${CMAKE_SOURCE_DIR}/server/src/frame_upload.cpp
  LIBS gs_protocol opencv_core opencv_imgcodecs)
target_include_directories(fuzz_frame_upload PRIVATE ${CMAKE_SOURCE_DIR}/server/include)
target_include_directories(fuzz_frame_upload SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

add_custom_target(fuzzers DEPENDS ${GS_FUZZ_TARGETS})
