#pragma once
// ros2:: C++ values <-> the C structs idlc generates from idl/ros2_messages.idl. Internal to
// gs_protocol (and its tests): the generated header stays out of the public include tree.

#include <dds/dds.h>

#include <cstring>
#include <memory>
#include <vector>

#include "gs/protocol/ros2/messages.h"
#include "ros2_messages.h"

namespace gs::protocol::ros2::idl {

// Memory a lowered sample borrows beyond the C++ value itself: arrays of nested C structs.
// The C sample's strings and byte sequences point into the C++ value (_release = false), so
// the value and the arena must outlive the sample; DDS only reads it.
class Arena {
 public:
  template <typename T>
  T* array(size_t n) {
    if (n == 0) return nullptr;
    auto block = std::make_unique<unsigned char[]>(n * sizeof(T));  // zeroed
    std::memset(block.get(), 0, n * sizeof(T));
    T* p = reinterpret_cast<T*>(block.get());
    blocks_.push_back(std::move(block));
    return p;
  }

 private:
  std::vector<std::unique_ptr<unsigned char[]>> blocks_;
};

// Per type: the generated struct, its descriptor, the DDS type name.
template <typename Msg>
struct Traits;

#define GS_ROS2_TRAITS(MSG, IDL)                                              \
  template <>                                                                 \
  struct Traits<MSG> {                                                        \
    using Idl = IDL;                                                          \
    static const dds_topic_descriptor_t* descriptor() { return &IDL##_desc; } \
  };
GS_ROS2_TRAITS(Time, builtin_interfaces_msg_dds__Time_)
GS_ROS2_TRAITS(Header, std_msgs_msg_dds__Header_)
GS_ROS2_TRAITS(String, std_msgs_msg_dds__String_)
GS_ROS2_TRAITS(Clock, rosgraph_msgs_msg_dds__Clock_)
GS_ROS2_TRAITS(Point, geometry_msgs_msg_dds__Point_)
GS_ROS2_TRAITS(Quaternion, geometry_msgs_msg_dds__Quaternion_)
GS_ROS2_TRAITS(Pose, geometry_msgs_msg_dds__Pose_)
GS_ROS2_TRAITS(PoseStamped, geometry_msgs_msg_dds__PoseStamped_)
GS_ROS2_TRAITS(TransformStamped, geometry_msgs_msg_dds__TransformStamped_)
GS_ROS2_TRAITS(TFMessage, tf2_msgs_msg_dds__TFMessage_)
GS_ROS2_TRAITS(Image, sensor_msgs_msg_dds__Image_)
GS_ROS2_TRAITS(CameraInfo, sensor_msgs_msg_dds__CameraInfo_)
GS_ROS2_TRAITS(Path, nav_msgs_msg_dds__Path_)
GS_ROS2_TRAITS(Marker, visualization_msgs_msg_dds__Marker_)
GS_ROS2_TRAITS(MarkerArray, visualization_msgs_msg_dds__MarkerArray_)
#undef GS_ROS2_TRAITS

// Every field is written (idlc's C mapping has no defaults).
void lower(const Duration& in, builtin_interfaces_msg_dds__Duration_& out, Arena& arena);
void lower(const Vector3& in, geometry_msgs_msg_dds__Vector3_& out, Arena& arena);
void lower(const Transform& in, geometry_msgs_msg_dds__Transform_& out, Arena& arena);
void lower(const ColorRGBA& in, std_msgs_msg_dds__ColorRGBA_& out, Arena& arena);
void lower(const RegionOfInterest& in, sensor_msgs_msg_dds__RegionOfInterest_& out, Arena& arena);
void lower(const CompressedImage& in, sensor_msgs_msg_dds__CompressedImage_& out, Arena& arena);
void lower(const UVCoordinate& in, visualization_msgs_msg_dds__UVCoordinate_& out, Arena& arena);
void lower(const MeshFile& in, visualization_msgs_msg_dds__MeshFile_& out, Arena& arena);
void lower(const Time& in, builtin_interfaces_msg_dds__Time_& out, Arena& arena);
void lower(const Header& in, std_msgs_msg_dds__Header_& out, Arena& arena);
void lower(const String& in, std_msgs_msg_dds__String_& out, Arena& arena);
void lower(const Clock& in, rosgraph_msgs_msg_dds__Clock_& out, Arena& arena);
void lower(const Point& in, geometry_msgs_msg_dds__Point_& out, Arena& arena);
void lower(const Quaternion& in, geometry_msgs_msg_dds__Quaternion_& out, Arena& arena);
void lower(const Pose& in, geometry_msgs_msg_dds__Pose_& out, Arena& arena);
void lower(const PoseStamped& in, geometry_msgs_msg_dds__PoseStamped_& out, Arena& arena);
void lower(const TransformStamped& in, geometry_msgs_msg_dds__TransformStamped_& out, Arena& arena);
void lower(const TFMessage& in, tf2_msgs_msg_dds__TFMessage_& out, Arena& arena);
void lower(const Image& in, sensor_msgs_msg_dds__Image_& out, Arena& arena);
void lower(const CameraInfo& in, sensor_msgs_msg_dds__CameraInfo_& out, Arena& arena);
void lower(const Path& in, nav_msgs_msg_dds__Path_& out, Arena& arena);
void lower(const Marker& in, visualization_msgs_msg_dds__Marker_& out, Arena& arena);
void lower(const MarkerArray& in, visualization_msgs_msg_dds__MarkerArray_& out, Arena& arena);

// Copies everything out of the C sample (which may be a DDS loan). A null string is "".
void raise(const builtin_interfaces_msg_dds__Duration_& in, Duration& out);
void raise(const geometry_msgs_msg_dds__Vector3_& in, Vector3& out);
void raise(const geometry_msgs_msg_dds__Transform_& in, Transform& out);
void raise(const std_msgs_msg_dds__ColorRGBA_& in, ColorRGBA& out);
void raise(const sensor_msgs_msg_dds__RegionOfInterest_& in, RegionOfInterest& out);
void raise(const sensor_msgs_msg_dds__CompressedImage_& in, CompressedImage& out);
void raise(const visualization_msgs_msg_dds__UVCoordinate_& in, UVCoordinate& out);
void raise(const visualization_msgs_msg_dds__MeshFile_& in, MeshFile& out);
void raise(const builtin_interfaces_msg_dds__Time_& in, Time& out);
void raise(const std_msgs_msg_dds__Header_& in, Header& out);
void raise(const std_msgs_msg_dds__String_& in, String& out);
void raise(const rosgraph_msgs_msg_dds__Clock_& in, Clock& out);
void raise(const geometry_msgs_msg_dds__Point_& in, Point& out);
void raise(const geometry_msgs_msg_dds__Quaternion_& in, Quaternion& out);
void raise(const geometry_msgs_msg_dds__Pose_& in, Pose& out);
void raise(const geometry_msgs_msg_dds__PoseStamped_& in, PoseStamped& out);
void raise(const geometry_msgs_msg_dds__TransformStamped_& in, TransformStamped& out);
void raise(const tf2_msgs_msg_dds__TFMessage_& in, TFMessage& out);
void raise(const sensor_msgs_msg_dds__Image_& in, Image& out);
void raise(const sensor_msgs_msg_dds__CameraInfo_& in, CameraInfo& out);
void raise(const nav_msgs_msg_dds__Path_& in, Path& out);
void raise(const visualization_msgs_msg_dds__Marker_& in, Marker& out);
void raise(const visualization_msgs_msg_dds__MarkerArray_& in, MarkerArray& out);

}  // namespace gs::protocol::ros2::idl
