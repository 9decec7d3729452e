gs_add_gtest(test_event_bus SOURCES test_event_bus.cpp LIBS gs_server)
gs_add_gtest(test_http_api SOURCES test_http_api.cpp LIBS gs_server PkgConfig::HTTPLIB)
gs_add_gtest(test_uav_registry SOURCES test_uav_registry.cpp LIBS gs_server)
gs_add_gtest(test_map_config SOURCES test_map_config.cpp LIBS gs_map_config)
