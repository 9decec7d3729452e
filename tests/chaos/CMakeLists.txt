# Chaos tests (issue 22): the faults a real fleet meets — processes killed, stopped, started
# late, duplicated, ghosts and forged inputs — against real gsd and uav-sim processes, each
# asserting the truthful outcome. Label `slow`.
gs_add_gtest(test_chaos_outcome SOURCES test_chaos_outcome.cpp
  LIBS gs_protocol gs_protocol_internal CycloneDDS::ddsc PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  LABELS slow integration chaos TIMEOUT 900)
target_include_directories(test_chaos_outcome PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration)
add_dependencies(test_chaos_outcome gsd uav-sim mission)

# gsd and the UAVs in two network namespaces joined by a veth pair, 10 % random loss by
# nftables (issue 22, item 6). Skips without root / CAP_NET_ADMIN or without nft. Its two tests
# run one at a time: run together under ctest -j2 both timed out (seen twice), alone each passes.
gs_add_gtest(test_chaos_network SOURCES test_chaos_network.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS slow integration chaos TIMEOUT 900 RESOURCE_LOCK chaos_netns)
target_include_directories(test_chaos_network PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration)
add_dependencies(test_chaos_network gsd uav-sim mission)
