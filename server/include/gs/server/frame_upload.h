#pragma once
// A depth frame uploaded over REST (the way in for tools without DDS): the parts as received,
// and their decoding into a protocol::DepthFrame for the UAV's registered camera. Decoding
// belongs to the HTTP layer, so the mission only ever sees validated frames.
//
// Check before decode: a PNG's header (IHDR) must declare the camera's width × height, 16 bits,
// one grey channel before a byte of it is decompressed, so a small file declaring a huge image
// costs nothing (issue 23).

#include <optional>
#include <string>

#include "gs/protocol/messages.h"
#include "gs/server/mission_service.h"

namespace gs::server {

struct FrameUpload {
  int uav_id = -1;
  std::string meta_json;    // pose, sequence number, stamp (see openapi.json)
  std::string depth_bytes;  // 16-bit grey PNG, or raw little-endian uint16 of width*height
  bool depth_is_png = true;
};

// The header fields of a PNG that decide what decoding it would cost.
struct PngHeader {
  uint32_t width = 0, height = 0;
  int bit_depth = 0, colour_type = 0;  // colour type 0 = grey
};
// Reads the signature and IHDR chunk only; nullopt if the bytes are not a PNG.
std::optional<PngHeader> readPngHeader(const std::string& bytes);

// Parses and checks the upload against `camera`; on success fills `frame` (validated with
// protocol::validate). The error names the part and field: meta.seq, meta.T_W_B.*, depth.
std::optional<ApiError> decodeFrameUpload(const FrameUpload& upload,
                                          const protocol::CameraModel& camera,
                                          protocol::DepthFrame* frame);

}  // namespace gs::server
