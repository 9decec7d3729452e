// The frame upload over REST: multipart parts 'meta' (JSON pose) and 'depth' (16-bit PNG or
// raw uint16), decoded by decodeFrameUpload against the UAV's registered camera.
#include <vector>

#include "gs/server/frame_upload.h"
#include "http_internal.h"
#include "http_multipart.h"

namespace gs::server::httpd {

Reply uploadFrame(MissionService* mission, int uid, const std::string& b, const RequestInfo& r) {
  std::vector<MultipartPart> parts;
  if (auto e = parseMultipart(r.body, b, &parts)) return errorReply(400, "body", *e);
  const MultipartPart* meta = nullptr;
  const MultipartPart* depth = nullptr;
  for (const auto& part : parts) {
    if (part.name == "meta" && !meta) meta = &part;
    if (part.name == "depth" && !depth) depth = &part;
  }
  if (!meta) return errorReply(400, "meta", "missing part");
  if (!depth) return errorReply(400, "depth", "missing part");
  FrameUpload up;
  up.uav_id = uid;
  up.meta_json = meta->content;
  up.depth_bytes = depth->content;
  up.depth_is_png = depth->content_type != "application/octet-stream";
  protocol::CameraModel camera;
  if (auto e = mission->uploadCamera(uid, &camera)) return errorReply(*e);
  protocol::DepthFrame frame;
  if (auto e = decodeFrameUpload(up, camera, &frame)) return errorReply(*e);
  json summary;
  if (auto e = mission->submitFrame(std::move(frame), &summary)) return errorReply(*e);
  return jsonReply(summary);
}

}  // namespace gs::server::httpd
