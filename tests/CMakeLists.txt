include(GoogleTest)

# Where the paper's real scenes live for tests that want them (absent for a user's clone:
# those tests skip with a message). Override with -DGS_SCENE_DIR=... or the env var.
set(GS_SCENE_DIR "${CMAKE_SOURCE_DIR}/../shared/scenes" CACHE PATH "Directory of real scene meshes")

# gs_add_gtest(NAME SOURCES ... LIBS ... [LABELS ...] [TIMEOUT s] [RESOURCE_LOCK name])
# RESOURCE_LOCK: the binary's tests never run at the same time as each other (or as other
# tests naming the same lock).
# One GoogleTest binary; each TEST becomes a ctest test carrying the labels.
function(gs_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT;RESOURCE_LOCK" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  gs_set_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  # gtest_discover_tests cannot pass a list-valued ENVIRONMENT property, so the test binary
  # is started through env(1) with the paths tests may need (discovery and runs alike).
  set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR
    "/usr/bin/env;GS_SCENE_DIR=${GS_SCENE_DIR};GS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;GS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  # gtest_discover_tests (CMake 3.25) flattens a list-valued property into its argument list:
  # LABELS would keep the first label and read the others as property names. One label made
  # of all of them ("slow-integration-chaos") still answers ctest's -L / -LE, which are regexes.
  string(REPLACE ";" "-" labels "${labels}")
  set(lock "")
  if(ARG_RESOURCE_LOCK)
    set(lock RESOURCE_LOCK ${ARG_RESOURCE_LOCK})
  endif()
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${labels}" TIMEOUT ${ARG_TIMEOUT} ${lock})
endfunction()

# gs_add_benchmark(NAME SOURCES ... LIBS ...): built by the test command, never run by ctest.
function(gs_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  gs_set_warnings(${name})
endfunction()

set(GS_TEST_MODULES protocol mapping planner sim_clients server experiments layering integration chaos web)
if(GS_BUILD_BENCHMARKS)
  list(APPEND GS_TEST_MODULES bench)
endif()
foreach(module ${GS_TEST_MODULES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
