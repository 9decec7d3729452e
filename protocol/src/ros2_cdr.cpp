#include "gs/protocol/ros2/cdr.h"

#include <dds/ddsi/ddsi_cdrstream.h>

#include <bit>
#include <cstring>

#include "ros2_idl_convert.h"

namespace gs::protocol::ros2 {
namespace {

constexpr uint32_t kXcdr1 = 1;  // CDR_ENC_VERSION_1 (q_protocol.h is not a public header)

}  // namespace

template <typename Msg>
const char* ddsTypeName() {
  return idl::Traits<Msg>::descriptor()->m_typename;
}

template <typename Msg>
std::vector<uint8_t> serialize(const Msg& message) {
  using Traits = idl::Traits<Msg>;
  typename Traits::Idl sample{};
  idl::Arena arena;
  idl::lower(message, sample, arena);
  dds_ostreamLE_t os;
  dds_ostreamLE_init(&os, 0, kXcdr1);
  dds_stream_writeLE(&os, reinterpret_cast<const char*>(&sample), Traits::descriptor()->m_ops);
  std::vector<uint8_t> out(4 + os.x.m_index);
  out[0] = 0x00;
  out[1] = 0x01;  // CDR_LE
  if (os.x.m_index > 0) std::memcpy(out.data() + 4, os.x.m_buffer, os.x.m_index);
  dds_ostreamLE_fini(&os);
  return out;
}

template <typename Msg>
Result<Msg> deserialize(const uint8_t* data, size_t size, size_t max_bytes) {
  using Traits = idl::Traits<Msg>;
  if (size < 4) return makeError("encapsulation", "shorter than the 4-byte CDR header");
  if (size > max_bytes) {
    return makeError("size", std::to_string(size) + " bytes, more than the limit of " +
                                 std::to_string(max_bytes));
  }
  if (data[0] != 0x00 || (data[1] != 0x00 && data[1] != 0x01)) {
    return makeError("encapsulation", "not plain CDR (XCDR1) in either byte order");
  }
  if (size == 4) return makeError(ddsTypeName<Msg>(), "no body after the CDR header");
  const bool little_endian = data[1] == 0x01;
  constexpr bool kHostLittle = std::endian::native == std::endian::little;
  // The normalizer checks every length and value against the type and swaps bytes in place.
  std::vector<char> body(data + 4, data + size);
  uint32_t end = 0;
  const auto body_size = static_cast<uint32_t>(body.size());
  if (dds_stream_normalize_data(body.data(), &end, body_size, little_endian != kHostLittle, kXcdr1,
                                Traits::descriptor()->m_ops) == nullptr) {
    return makeError(ddsTypeName<Msg>(), "malformed CDR (truncated, bad length or value)");
  }
  if (body_size - end > 3) {
    return makeError(ddsTypeName<Msg>(), std::to_string(body_size - end) +
                                             " bytes after the message (at most 3 of padding)");
  }
  typename Traits::Idl sample{};
  dds_istream_t is;
  dds_istream_init(&is, end, body.data(), kXcdr1);
  dds_stream_read(&is, reinterpret_cast<char*>(&sample), Traits::descriptor()->m_ops);
  dds_istream_fini(&is);
  Msg out;
  idl::raise(sample, out);
  dds_stream_free_sample(&sample, Traits::descriptor()->m_ops);
  return out;
}

#define GS_ROS2_INSTANTIATE(MSG)                            \
  template const char* ddsTypeName<MSG>();                  \
  template std::vector<uint8_t> serialize<MSG>(const MSG&); \
  template Result<MSG> deserialize<MSG>(const uint8_t*, size_t, size_t);
GS_ROS2_INSTANTIATE(Time)
GS_ROS2_INSTANTIATE(Header)
GS_ROS2_INSTANTIATE(String)
GS_ROS2_INSTANTIATE(Clock)
GS_ROS2_INSTANTIATE(Point)
GS_ROS2_INSTANTIATE(Quaternion)
GS_ROS2_INSTANTIATE(Pose)
GS_ROS2_INSTANTIATE(PoseStamped)
GS_ROS2_INSTANTIATE(TransformStamped)
GS_ROS2_INSTANTIATE(TFMessage)
GS_ROS2_INSTANTIATE(Image)
GS_ROS2_INSTANTIATE(CameraInfo)
GS_ROS2_INSTANTIATE(Path)
GS_ROS2_INSTANTIATE(Marker)
GS_ROS2_INSTANTIATE(MarkerArray)
#undef GS_ROS2_INSTANTIATE

}  // namespace gs::protocol::ros2
