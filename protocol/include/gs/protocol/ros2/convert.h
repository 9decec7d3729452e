#pragma once
// The station's messages <-> ROS 2 messages on the ROS 2 wire (issue 24). Everything read
// from ROS 2 goes through here, and from here through the same validate() as the native path:
// a ROS 2 UAV gets no check a native one does not.
//
// Frames: the world frame is "map" (ENU, REP-103/105), UAV k's body is "uav<k>/base_link"
// (FLU), its camera optical frame "uav<k>/camera" (z forward, x right, y down).
// Times: the station's sim time, as builtin_interfaces/Time.
//
// Plans (nav_msgs/Path on rt/uav<k>/plan):
//   header.stamp      the plan's identity: the sim time it was made, strictly increasing per
//                     UAV (a plan made in the same instant as the previous one is 1 ns later);
//   header.frame_id   "map";
//   poses[i]          waypoint i: position, and yaw as a rotation about z;
//   poses[i].header   frame_id "map" to fly through the waypoint, "map:capture" to capture a
//                     depth frame on arrival (the pose's frame is "map" either way);
//                     stamp = how long to hover on arrival after sensing (Waypoint::hold_s),
//                     a duration, 0 for most waypoints.
// UAV reports (std_msgs/String on rt/uav<k>/status), a JSON object:
//   {"state": "idle"|"flying"|"capturing"|"done", "plan_stamp_ns": <header.stamp of the plan
//    being flown, 0 before the first>, "waypoint": <next waypoint index>,
//    "distance_m": <distance flown so far>}
//   "done" with a plan's stamp says that plan was flown to its end.

#include <cstdint>
#include <string>

#include "gs/protocol/messages.h"
#include "gs/protocol/result.h"
#include "gs/protocol/ros2/messages.h"
#include "gs/protocol/validation.h"

namespace gs::protocol::ros2 {

inline constexpr const char* kWorldFrame = "map";
inline constexpr const char* kCaptureFrame = "map:capture";

std::string bodyFrame(uint32_t uav_id);    // "uav<k>/base_link"
std::string cameraFrame(uint32_t uav_id);  // "uav<k>/camera"

// Negative times are clamped to 0 (sim time starts at 0).
Time toRosTime(int64_t ns);
int64_t fromRosTime(const Time& t);  // nanosec >= 1e9 is refused by the callers below

// ---- station -> ROS 2 ----
Path toRosPath(const PathAssignment& plan, int64_t stamp_ns);
TransformStamped toRosTransform(uint32_t uav_id, const protocol::Pose& T_W_B, int64_t stamp_ns);
PoseStamped toRosPose(const protocol::Pose& T_W_B, int64_t stamp_ns);
// 16UC1, millimetres, little-endian, in the UAV's camera frame.
Image toRosDepth(uint32_t uav_id, const DepthImage& image, int64_t stamp_ns);
CameraInfo toRosCameraInfo(uint32_t uav_id, const CameraModel& camera, int64_t stamp_ns);

// ---- ROS 2 -> station (validated; errors name the field) ----
// The UAV side of a plan: its waypoints, checked like a native PathAssignment.
Result<PathAssignment> fromRosPath(const Path& path, uint32_t uav_id, uint64_t plan_id,
                                   const ValidationLimits& limits = {});
// frame_id must be "map"; position within the bounds; |q| within tolerance of 1.
Result<protocol::Pose> fromRosPose(const PoseStamped& pose, const ValidationLimits& limits = {});
// 16UC1 (mm; either byte order; 0 = no return, as the native protocol) or 32FC1 (m, REP-117:
// +Inf = no return -> 0; -Inf, NaN, <= 0 = unusable -> 1 mm, below every min range, so the
// station uses nothing of that ray; beyond 65.535 m -> 0). step must be at least a row and
// data exactly step * height.
Result<DepthImage> fromRosDepth(const Image& image, const ValidationLimits& limits = {});
// A pinhole camera: k's intrinsics, zero (or no) distortion, no binning or ROI (the depth is
// rectified: image_rect_raw). ROS's CameraInfo has no ranges or mounting: those come from
// `mounting` (the scenario's camera).
Result<CameraModel> fromRosCameraInfo(const CameraInfo& info, const CameraModel& mounting,
                                      const ValidationLimits& limits = {});

struct UavReport {
  UavStatus status = UavStatus::kIdle;
  int64_t plan_stamp_ns = 0;
  uint32_t waypoint_index = 0;
  double distance_flown_m = 0.0;
  friend bool operator==(const UavReport&, const UavReport&) = default;
};
String toRosStatus(const UavReport& report);
// At most 1 KiB of JSON; unknown states and fields of the wrong type are refused.
Result<UavReport> fromRosStatus(const String& text, const ValidationLimits& limits = {});

}  // namespace gs::protocol::ros2
