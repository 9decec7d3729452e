#pragma once
// Strict checks of every field that crosses a process boundary. Each function returns the
// first offending field (dotted path, e.g. "camera.fx", "waypoints[3].z") and the reason.

#include <cstdint>
#include <unordered_map>

#include "gs/protocol/messages.h"
#include "gs/protocol/result.h"

namespace gs::protocol {

struct ValidationLimits {
  uint32_t max_image_side = 4096;  // pixels, width and height
  // width × height: 2048² (an 8 MiB depth frame). Bounds what one frame may make the station
  // allocate, and the DDS sample size (dds.h): 1280 × 720 depth cameras fit three times over.
  uint64_t max_image_pixels = 4194304;
  double max_range_m = 100.0;           // camera max range ceiling
  double coordinate_bound_m = 10000.0;  // |x|, |y|, |z| of every position
  double max_speed_mps = 100.0;         // |velocity| components
  double quaternion_tolerance = 1e-3;   // | |q| - 1 |
  size_t max_waypoints = 100000;        // matches the IDL bound
  double max_hold_s = 3600.0;           // [s] longest hover a waypoint may ask for
  uint32_t max_uav_id = 255;            // ids are 0..max_uav_id
  double max_distance_flown_m = 1e7;
};

Status validateUavId(uint32_t uav_id, const ValidationLimits& limits = {},
                     const char* field = "uav_id");
Status validateProtocolVersion(uint32_t version, const char* field = "protocol_version");
Status validatePosition(const Eigen::Vector3d& p, const std::string& field,
                        const ValidationLimits& limits = {});
Status validatePose(const Pose& pose, const std::string& field,
                    const ValidationLimits& limits = {});
// Width and height within max_image_side and their product within max_image_pixels.
Status validateImageSize(uint64_t width, uint64_t height, const std::string& field,
                         const ValidationLimits& limits = {});
Status validateCamera(const CameraModel& camera, const std::string& field = "camera",
                      const ValidationLimits& limits = {});
Status validateDepthImage(const DepthImage& image, const std::string& field = "image",
                          const ValidationLimits& limits = {});

Status validate(const UavHello& m, const ValidationLimits& limits = {});
Status validate(const DepthFrame& m, const ValidationLimits& limits = {});
Status validate(const UavState& m, const ValidationLimits& limits = {});
Status validate(const PathAssignment& m, const ValidationLimits& limits = {});
Status validate(const MissionState& m, const ValidationLimits& limits = {});
Status validate(const ClockTick& m, const ValidationLimits& limits = {});
Status validate(const StepDone& m, const ValidationLimits& limits = {});

// A frame whose image size differs from the camera its UAV registered with.
Status validateFrameMatchesCamera(const DepthFrame& frame, const CameraModel& camera);

// Per-UAV strictly increasing sequence numbers. Not thread-safe: one per ingestion thread.
class SequenceTracker {
 public:
  // How far ahead of the last accepted number (0 before the first) a sequence number may
  // jump. A frame far outside the window is refused rather than accepted: one forged number
  // near 2^64 would otherwise make every later genuine frame "not greater" (issue 22). A UAV
  // at 30 frames/s takes an hour to number 100 000 frames.
  static constexpr uint64_t kDefaultMaxJump = 100000;
  explicit SequenceTracker(uint64_t max_jump = kDefaultMaxJump) : max_jump_(max_jump) {}

  // Accepts and records seq if it is greater than the last accepted one for this UAV, and at
  // most max_jump ahead of it.
  Status accept(uint32_t uav_id, uint64_t seq, const char* field = "seq");
  // Forgets a UAV, e.g. when it re-registers after being lost and restarts its counter.
  void reset(uint32_t uav_id) { last_.erase(uav_id); }
  bool has(uint32_t uav_id) const { return last_.count(uav_id) != 0; }
  uint64_t last(uint32_t uav_id) const;

 private:
  uint64_t max_jump_;
  std::unordered_map<uint32_t, uint64_t> last_;
};

}  // namespace gs::protocol
