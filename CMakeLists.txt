cmake_minimum_required(VERSION 3.22)
project(ground_station VERSION 0.1.0 LANGUAGES C CXX)
# C is enabled because Cyclone DDS's idlc generates C sources for the wire types.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(GS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GS_BUILD_TESTS "Build unit/integration tests and benchmarks" ON)
option(GS_WERROR "Treat warnings in project code as errors" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(GS_TSAN "Build with ThreadSanitizer (not together with GS_SANITIZE)" OFF)
option(GS_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang), everything under ASan+UBSan" OFF)
option(GS_BUILD_BENCHMARKS "Build the benchmarks (with GS_BUILD_TESTS)" ON)

if(GS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GS_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # Coverage feedback for every library; the harnesses themselves link -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
elseif(GS_SANITIZE AND GS_TSAN)
  message(FATAL_ERROR "GS_SANITIZE (ASan+UBSan) and GS_TSAN cannot be combined")
elseif(GS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(GS_TSAN)
  # mapping/src/projective_integration.cc drops its target_clones (ifunc) under TSan.
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(GsHelpers)
include(Dependencies)

# Modules in dependency order (server -> planner -> mapping; server, sim_clients -> protocol;
# experiments, last, may use any of them).
foreach(module protocol mapping planner sim_clients server experiments)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

if(GS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(GS_FUZZ)
  add_subdirectory(fuzz)
endif()

add_custom_target(format-check
  COMMAND ${CMAKE_SOURCE_DIR}/scripts/format.sh --check
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  COMMENT "Checking clang-format on every project source")
