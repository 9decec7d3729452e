# Every third-party dependency, found once, with the Debian package to install when missing.
# scripts/install-deps.sh installs all of them.
include(FindPkgConfig)

macro(gs_require found_var what debian_pkg)
  if(NOT ${found_var})
    message(FATAL_ERROR "${what} not found: install the Debian package '${debian_pkg}' "
                        "(or run scripts/install-deps.sh)")
  endif()
endmacro()

find_package(Threads REQUIRED)

find_package(Eigen3 3.3 QUIET NO_MODULE)
gs_require(Eigen3_FOUND "Eigen3" "libeigen3-dev")

find_package(nlohmann_json 3 QUIET)
gs_require(nlohmann_json_FOUND "nlohmann-json" "nlohmann-json3-dev")

find_package(yaml-cpp QUIET)
gs_require(yaml-cpp_FOUND "yaml-cpp" "libyaml-cpp-dev")

find_package(spdlog QUIET)
gs_require(spdlog_FOUND "spdlog" "libspdlog-dev")

find_package(OpenSSL QUIET)
gs_require(OpenSSL_FOUND "OpenSSL" "libssl-dev")

find_package(CLI11 QUIET)
gs_require(CLI11_FOUND "CLI11" "libcli11-dev")

# Cyclone DDS: the C library from cyclonedds-dev, idlc from cyclonedds-tools (only a Recommends).
find_package(CycloneDDS QUIET)
gs_require(CycloneDDS_FOUND "Cyclone DDS" "cyclonedds-dev")
if(NOT TARGET CycloneDDS::idlc)
  find_program(GS_IDLC idlc)
  gs_require(GS_IDLC "Cyclone DDS IDL compiler idlc" "cyclonedds-tools")
endif()

find_package(octomap QUIET)
gs_require(octomap_FOUND "OctoMap" "liboctomap-dev")
add_library(gs_octomap INTERFACE)
target_include_directories(gs_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(gs_octomap INTERFACE ${OCTOMAP_LIBRARIES})

# OMPL on Debian 12 exports variables only, and OMPL_LIBRARIES names boost .so files that
# exist only with the boost -dev packages; link libompl.so itself.
find_path(GS_OMPL_INCLUDE_DIR ompl/config.h PATH_SUFFIXES ompl-1.5 ompl)
find_library(GS_OMPL_LIBRARY ompl)
gs_require(GS_OMPL_LIBRARY "OMPL" "libompl-dev")
add_library(gs_ompl INTERFACE)
target_include_directories(gs_ompl SYSTEM INTERFACE ${GS_OMPL_INCLUDE_DIR})
target_link_libraries(gs_ompl INTERFACE ${GS_OMPL_LIBRARY})

find_package(embree 3 QUIET)
gs_require(embree_FOUND "Embree 3" "libembree-dev")

find_package(assimp QUIET)
gs_require(assimp_FOUND "Assimp" "libassimp-dev")

# OpenCV's CMake config ships only with libopencv-dev.
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
gs_require(OpenCV_FOUND "OpenCV" "libopencv-dev")

# cpp-httplib on Debian is found through pkg-config.
pkg_check_modules(HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
gs_require(HTTPLIB_FOUND "cpp-httplib" "libcpp-httplib-dev")

if(GS_BUILD_TESTS)
  find_package(GTest QUIET)
  gs_require(GTest_FOUND "GoogleTest" "libgtest-dev")
  find_package(benchmark QUIET)
  gs_require(benchmark_FOUND "Google Benchmark" "libbenchmark-dev")
endif()

# PCL is used by gs-eval only (sim_clients/eval); keep it out of every other library.
find_package(PCL 1.12 QUIET COMPONENTS common kdtree io)
gs_require(PCL_FOUND "PCL" "libpcl-dev")
