# Chaos tests (issue 22): the faults a real fleet meets — processes killed, stopped, started
# late, duplicated, ghosts and forged inputs — against real gsd and uav-sim processes, each
# asserting the truthful outcome. Label `slow`.
gs_add_gtest(test_chaos_outcome SOURCES test_chaos_outcome.cpp
  LIBS gs_protocol gs_protocol_internal CycloneDDS::ddsc PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  LABELS slow integration chaos TIMEOUT 900)
target_include_directories(test_chaos_outcome PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration)
add_dependencies(test_chaos_outcome gsd uav-sim mission)
