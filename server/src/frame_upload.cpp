#include "gs/server/frame_upload.h"

#include <opencv2/imgcodecs.hpp>

#include <cstring>

#include "gs/protocol/json.h"
#include "gs/protocol/validation.h"

namespace gs::server {
namespace {

using nlohmann::json;

uint32_t bigEndian32(const std::string& b, size_t at) {
  return (uint32_t(uint8_t(b[at])) << 24) | (uint32_t(uint8_t(b[at + 1])) << 16) |
         (uint32_t(uint8_t(b[at + 2])) << 8) | uint32_t(uint8_t(b[at + 3]));
}

std::string size(uint32_t w, uint32_t h) { return std::to_string(w) + "x" + std::to_string(h); }

std::optional<ApiError> decodePng(const std::string& bytes, const protocol::CameraModel& camera,
                                  std::vector<uint16_t>* depth_mm) {
  const auto header = readPngHeader(bytes);
  if (!header) return ApiError{400, "depth", "not a PNG image (bad signature or IHDR)"};
  if (header->width != camera.width || header->height != camera.height) {
    return ApiError{400, "depth",
                    "image is " + size(header->width, header->height) + ", camera is " +
                        size(camera.width, camera.height)};
  }
  if (header->bit_depth != 16 || header->colour_type != 0) {
    return ApiError{400, "depth", "PNG must be 16-bit single channel"};
  }
  const std::vector<uint8_t> buf(bytes.begin(), bytes.end());
  cv::Mat img;
  try {
    img = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    img = cv::Mat();
  }
  if (img.empty()) return ApiError{400, "depth", "not a decodable PNG image"};
  // The header said so, but the decoder is the authority on what it produced.
  if (img.type() != CV_16UC1 || static_cast<uint32_t>(img.cols) != camera.width ||
      static_cast<uint32_t>(img.rows) != camera.height) {
    return ApiError{400, "depth", "decoded image does not match its PNG header"};
  }
  depth_mm->resize(size_t{camera.width} * camera.height);
  for (int v = 0; v < img.rows; ++v) {
    std::memcpy(&(*depth_mm)[size_t(v) * camera.width], img.ptr<uint16_t>(v),
                camera.width * sizeof(uint16_t));
  }
  return std::nullopt;
}

}  // namespace

std::optional<PngHeader> readPngHeader(const std::string& b) {
  static const char kSignature[8] = {'\x89', 'P', 'N', 'G', '\r', '\n', '\x1a', '\n'};
  // signature(8) + IHDR length(4) + "IHDR"(4) + width(4) + height(4) + depth(1) + colour(1)
  if (b.size() < 26 || std::memcmp(b.data(), kSignature, 8) != 0) return std::nullopt;
  if (bigEndian32(b, 8) != 13 || b.compare(12, 4, "IHDR") != 0) return std::nullopt;
  PngHeader h;
  h.width = bigEndian32(b, 16);
  h.height = bigEndian32(b, 20);
  h.bit_depth = uint8_t(b[24]);
  h.colour_type = uint8_t(b[25]);
  return h;
}

std::optional<ApiError> decodeFrameUpload(const FrameUpload& up,
                                          const protocol::CameraModel& camera,
                                          protocol::DepthFrame* frame) {
  const json meta = json::parse(up.meta_json, nullptr, false);
  if (meta.is_discarded() || !meta.is_object()) return ApiError{400, "meta", "not a JSON object"};
  protocol::DepthFrame f;
  f.uav_id = static_cast<uint32_t>(up.uav_id);
  if (!meta.contains("seq") || !meta["seq"].is_number_unsigned()) {
    return ApiError{400, "meta.seq", "missing or not a non-negative integer"};
  }
  f.seq = meta["seq"].get<uint64_t>();
  if (meta.contains("stamp_ns")) {
    if (!meta["stamp_ns"].is_number_integer()) {
      return ApiError{400, "meta.stamp_ns", "not an integer"};
    }
    f.stamp_ns = meta["stamp_ns"].get<int64_t>();
  }
  if (!meta.contains("T_W_B")) return ApiError{400, "meta.T_W_B", "missing pose"};
  auto pose = protocol::fromJson<protocol::Pose>(meta["T_W_B"]);
  if (!pose.ok()) return ApiError{400, "meta.T_W_B." + pose.error().field, pose.error().reason};
  f.T_W_B = *pose;

  f.image.width = camera.width;
  f.image.height = camera.height;
  if (up.depth_is_png) {
    if (auto e = decodePng(up.depth_bytes, camera, &f.image.depth_mm)) return e;
  } else {
    const size_t expected = size_t{camera.width} * camera.height * sizeof(uint16_t);
    if (up.depth_bytes.size() != expected) {
      return ApiError{400, "depth",
                      "raw depth must be width*height*2 = " + std::to_string(expected) + " bytes"};
    }
    f.image.depth_mm.resize(size_t{camera.width} * camera.height);
    std::memcpy(f.image.depth_mm.data(), up.depth_bytes.data(), expected);
  }
  if (auto e = protocol::validate(f)) return ApiError{400, e->field, e->reason};
  *frame = std::move(f);
  return std::nullopt;
}

}  // namespace gs::server
