// libFuzzer harness: the REST frame upload decoder (server frame_upload: readPngHeader and
// decodeFrameUpload) against a fixed 16x12 camera. Input layout (see fuzz/README.md):
//   byte 0       flags: bit 0 = the depth part is a PNG (else raw little-endian uint16)
//   bytes 1..2   length L of the meta part, little endian (clamped to what is there)
//   L bytes      the meta JSON (pose, seq, stamp)
//   the rest     the depth part
// A frame that decodes must be valid, of the camera's size, and for this UAV.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "gs/protocol/validation.h"
#include "gs/server/frame_upload.h"

namespace {

gs::protocol::CameraModel fuzzCamera() {
  gs::protocol::CameraModel c;
  c.width = 16;
  c.height = 12;
  c.fx = c.fy = 12.0;
  c.cx = 7.5;
  c.cy = 5.5;
  c.min_range_m = 0.2;
  c.max_range_m = 10.0;
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 3) return 0;
  static const gs::protocol::CameraModel camera = fuzzCamera();
  gs::server::FrameUpload upload;
  upload.uav_id = 3;
  upload.depth_is_png = (data[0] & 1) != 0;
  size_t meta_len = size_t{data[1]} | (size_t{data[2]} << 8);
  if (meta_len > size - 3) meta_len = size - 3;
  upload.meta_json.assign(reinterpret_cast<const char*>(data) + 3, meta_len);
  upload.depth_bytes.assign(reinterpret_cast<const char*>(data) + 3 + meta_len,
                            size - 3 - meta_len);

  const auto header = gs::server::readPngHeader(upload.depth_bytes);
  gs::protocol::DepthFrame frame;
  const auto error = gs::server::decodeFrameUpload(upload, camera, &frame);
  if (error) {
    GS_FUZZ_CHECK(error->http_status >= 400 && error->http_status < 500);
    GS_FUZZ_CHECK(!error->reason.empty());
    return 0;
  }
  if (upload.depth_is_png) {
    GS_FUZZ_CHECK(header.has_value());
    GS_FUZZ_CHECK(header->width == camera.width && header->height == camera.height);
  }
  GS_FUZZ_CHECK(frame.uav_id == 3);
  GS_FUZZ_CHECK(frame.image.width == camera.width && frame.image.height == camera.height);
  GS_FUZZ_CHECK(frame.image.depth_mm.size() == size_t{camera.width} * camera.height);
  GS_FUZZ_CHECK(!gs::protocol::validate(frame));
  return 0;
}
