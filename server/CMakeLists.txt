# The scenario's map as a Mapper config: gsd's and the experiment tools' (gs-oracle), without
# the transport.
gs_add_library(gs_map_config SOURCES src/map_config.cpp PUBLIC_LIBS gs_protocol gs_mapping)

# The frame journal (issue 22 item 4): accepted frames on disk, for resume after a crash.
# CRC-32 from zlib, optional depth compression from zstd (libzstd-dev ships no CMake package).
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
gs_add_library(gs_frame_journal SOURCES src/frame_journal.cpp src/frame_journal_reader.cpp PUBLIC_LIBS gs_protocol
  Threads::Threads PRIVATE_LIBS ZLIB::ZLIB PkgConfig::ZSTD)

# The REST front end is Boost.Beast on Asio (header-only, libboost-dev) and hashes tokens
# with OpenSSL's libcrypto (libssl-dev) for its constant-time comparison.
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)

gs_add_library(gs_server
  SOURCES
    src/event_bus.cpp
    src/http_api.cpp
    src/http_auth.cpp
    src/http_events.cpp
    src/http_routes.cpp
    src/http_session.cpp
    src/http_upload.cpp
    src/http_multipart.cpp
    src/static_files.cpp
    src/uav_registry.cpp
    src/fleet_registry.cpp
    src/thread_pool.cpp
    src/map_pipeline.cpp
    src/mission_clock.cpp
    src/planning_step.cpp
    src/mission_view.cpp
    src/mission_outputs.cpp
    src/frame_upload.cpp
    src/mission.cpp
    src/dds_bridge.cpp
    src/ros2_bridge.cpp
    src/fleet_separation.cpp
  PUBLIC_LIBS gs_protocol gs_mapping gs_map_config gs_planner gs_frame_journal nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_LIBS Boost::headers OpenSSL::Crypto spdlog::spdlog opencv_core opencv_imgcodecs)

gs_add_executable(gsd SOURCES tools/gsd_main.cpp LIBS gs_server CLI11::CLI11 spdlog::spdlog)
# The dashboard is served from the source tree unless --static-dir says otherwise.
target_compile_definitions(gsd PRIVATE GS_DEFAULT_STATIC_DIR="${CMAKE_SOURCE_DIR}/web_static")
