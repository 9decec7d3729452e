gs_add_library(gs_server
  SOURCES
    src/event_bus.cpp
    src/http_api.cpp
    src/uav_registry.cpp
  PUBLIC_LIBS gs_protocol nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_LIBS PkgConfig::HTTPLIB spdlog::spdlog)
