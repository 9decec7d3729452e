# Wire types: IDL compiled by Cyclone's idlc into C, wrapped so the generated header stays
# private to this library (and to its tests, through gs_protocol_internal).
idlc_generate(TARGET gs_protocol_idl FILES idl/gs_messages.idl DEFAULT_EXTENSIBILITY final)

gs_add_library(gs_protocol
  SOURCES
    src/messages.cpp
    src/validation.cpp
    src/json.cpp
    src/idl_convert.cpp
    src/dds_config.cpp
    src/dds.cpp
    src/scenario.cpp
  PUBLIC_LIBS Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_LIBS gs_protocol_idl CycloneDDS::ddsc yaml-cpp)

# For tests of the IDL conversions only: the private headers, nothing compiled twice.
add_library(gs_protocol_internal INTERFACE)
target_include_directories(gs_protocol_internal INTERFACE
  ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(gs_protocol_internal INTERFACE gs_protocol CycloneDDS::ddsc)
add_dependencies(gs_protocol_internal gs_protocol_idl_generate)
