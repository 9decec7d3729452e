# Wire types: IDL compiled by Cyclone's idlc into C, wrapped so the generated header stays
# private to this library (and to its tests, through gs_protocol_internal).
idlc_generate(TARGET gs_protocol_idl FILES idl/gs_messages.idl DEFAULT_EXTENSIBILITY final)
# ROS 2's types as rmw_cyclonedds puts them on the wire: case-sensitive names, no type
# information (ROS 2 sends none), final.
idlc_generate(TARGET gs_ros2_idl FILES idl/ros2_messages.idl DEFAULT_EXTENSIBILITY final
  FEATURES case-sensitive NO_TYPE_INFO)

gs_add_library(gs_protocol
  SOURCES
    src/messages.cpp
    src/validation.cpp
    src/json.cpp
    src/idl_convert.cpp
    src/dds_config.cpp
    src/dds.cpp
    src/scenario.cpp
    src/fleet_keys.cpp
    src/ros2_idl_convert.cpp
    src/ros2_convert.cpp
    src/ros2_cdr.cpp
    src/ros2_dds.cpp
  PUBLIC_LIBS Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_LIBS gs_protocol_idl gs_ros2_idl CycloneDDS::ddsc yaml-cpp OpenSSL::Crypto)

# Debian's Cyclone DDS keeps its security plugins (libdds_security_auth/_ac/_crypto) in a
# private directory: find it here, so a participant can load them by full path.
find_library(GS_DDS_SECURITY_AUTH dds_security_auth PATH_SUFFIXES libddsc0debian
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE})
if(GS_DDS_SECURITY_AUTH)
  get_filename_component(GS_DDS_SECURITY_LIB_DIR ${GS_DDS_SECURITY_AUTH} DIRECTORY)
else()
  message(WARNING "Cyclone DDS security plugins not found: --security will fail at run time")
  set(GS_DDS_SECURITY_LIB_DIR "")
endif()
set_source_files_properties(src/dds.cpp PROPERTIES
  COMPILE_DEFINITIONS "GS_DDS_SECURITY_LIB_DIR=\"${GS_DDS_SECURITY_LIB_DIR}\"")

# For tests of the IDL conversions only: the private headers, nothing compiled twice.
add_library(gs_protocol_internal INTERFACE)
target_include_directories(gs_protocol_internal INTERFACE
  ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(gs_protocol_internal INTERFACE gs_protocol CycloneDDS::ddsc)
add_dependencies(gs_protocol_internal gs_protocol_idl_generate gs_ros2_idl_generate)
