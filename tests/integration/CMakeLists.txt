# Integration tests: real gsd / uav-sim / mission processes. Label `slow`.
gs_add_gtest(test_mission_run SOURCES test_mission_run.cpp
  LIBS gs_protocol nlohmann_json::nlohmann_json LABELS slow integration TIMEOUT 900)
add_dependencies(test_mission_run mission gsd uav-sim gs-oracle)
gs_add_gtest(test_mission_run_ros2 SOURCES test_mission_run_ros2.cpp
  LIBS gs_protocol nlohmann_json::nlohmann_json LABELS slow integration TIMEOUT 900)
add_dependencies(test_mission_run_ros2 mission gsd uav-sim)
gs_add_gtest(test_gsd_fleet SOURCES test_gsd_fleet.cpp
  LIBS gs_protocol gs_protocol_internal CycloneDDS::ddsc PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  LABELS slow integration TIMEOUT 600)
add_dependencies(test_gsd_fleet gsd uav-sim)
gs_add_gtest(test_gsd_rest SOURCES test_gsd_rest.cpp
  LIBS gs_protocol PkgConfig::HTTPLIB nlohmann_json::nlohmann_json assimp::assimp
       opencv_core opencv_imgcodecs
  LABELS slow integration TIMEOUT 300)
target_include_directories(test_gsd_rest SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(test_gsd_rest gsd)
gs_add_gtest(test_fleet_security SOURCES test_fleet_security.cpp
  LIBS gs_protocol PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  LABELS slow integration TIMEOUT 600)
add_dependencies(test_fleet_security gsd uav-sim)
gs_add_gtest(test_ros2_wire SOURCES test_ros2_wire.cpp
  LIBS gs_protocol PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  LABELS slow integration TIMEOUT 600)
add_dependencies(test_ros2_wire gsd uav-sim)
