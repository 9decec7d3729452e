#pragma once
#include <cstdint>

namespace gs::protocol {

// Wire protocol version carried by UavHello. Bump on any incompatible change to
// protocol/idl/gs_messages.idl or to the JSON codecs; the station refuses other versions.
inline constexpr uint32_t kProtocolVersion = 4;

}  // namespace gs::protocol
