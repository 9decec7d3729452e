#pragma once
// The ROS 2 wire form of the ros2:: messages, without DDS: the bytes a ROS 2 publisher
// (rmw_cyclonedds) puts in a DATA submessage. Used by the golden-fixture tests and by tools;
// the transport (ros2/dds.h) lets Cyclone serialize, with the same type descriptors.
//
// Encoding: XCDR1 (plain CDR), a 4-byte encapsulation header (CDR_LE = 00 01 00 00 or
// CDR_BE = 00 00 00 00) then the body, aligned from the body's start. Keyless, final.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gs/protocol/result.h"
#include "gs/protocol/ros2/messages.h"

namespace gs::protocol::ros2 {

// The DDS type name ROS 2 registers, e.g. "nav_msgs::msg::dds_::Path_".
template <typename Msg>
const char* ddsTypeName();

// Little-endian, with the encapsulation header.
template <typename Msg>
std::vector<uint8_t> serialize(const Msg& message);

// Either byte order. Refuses, naming the reason: a missing or unknown encapsulation header,
// anything Cyclone's normalizer refuses (truncated, a length beyond the data, a bool other
// than 0/1, a string without its terminator), trailing bytes beyond CDR's 3 bytes of padding,
// and samples larger than max_bytes. Never throws.
template <typename Msg>
Result<Msg> deserialize(const uint8_t* data, size_t size, size_t max_bytes = size_t{64} << 20);

}  // namespace gs::protocol::ros2
