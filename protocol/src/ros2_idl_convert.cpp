#include "ros2_idl_convert.h"

#include <algorithm>

namespace gs::protocol::ros2::idl {
namespace {

// Strings and byte sequences borrow the C++ value's memory; DDS only reads a lowered sample.
char* borrow(const std::string& s) { return const_cast<char*>(s.c_str()); }

template <typename Seq, typename T>
void borrow(const std::vector<T>& in, Seq& out) {
  out._maximum = out._length = static_cast<uint32_t>(in.size());
  out._buffer = in.empty() ? nullptr : const_cast<T*>(in.data());
  out._release = false;
}

std::string text(const char* s) { return s ? std::string(s) : std::string(); }

template <typename T, typename Seq>
std::vector<T> copyOf(const Seq& seq) {
  if (seq._length == 0 || seq._buffer == nullptr) return {};
  return std::vector<T>(seq._buffer, seq._buffer + seq._length);
}

// Sequences of structs: each element lowered into the arena.
template <typename Seq, typename T>
void lowerEach(const std::vector<T>& in, Seq& out, Arena& arena) {
  using Elem = std::remove_pointer_t<decltype(out._buffer)>;
  Elem* elems = arena.array<Elem>(in.size());
  for (size_t i = 0; i < in.size(); ++i) lower(in[i], elems[i], arena);
  out._maximum = out._length = static_cast<uint32_t>(in.size());
  out._buffer = elems;
  out._release = false;
}

template <typename T, typename Seq>
void raiseEach(const Seq& seq, std::vector<T>& out) {
  out.clear();
  if (seq._buffer == nullptr) return;
  out.resize(seq._length);
  for (uint32_t i = 0; i < seq._length; ++i) raise(seq._buffer[i], out[i]);
}

}  // namespace

void lower(const Duration& in, builtin_interfaces_msg_dds__Duration_& out, Arena&) {
  out.sec = in.sec;
  out.nanosec = in.nanosec;
}
void raise(const builtin_interfaces_msg_dds__Duration_& in, Duration& out) {
  out.sec = in.sec;
  out.nanosec = in.nanosec;
}
void lower(const Vector3& in, geometry_msgs_msg_dds__Vector3_& out, Arena&) {
  out.x = in.x;
  out.y = in.y;
  out.z = in.z;
}
void raise(const geometry_msgs_msg_dds__Vector3_& in, Vector3& out) {
  out.x = in.x;
  out.y = in.y;
  out.z = in.z;
}
void lower(const Transform& in, geometry_msgs_msg_dds__Transform_& out, Arena& arena) {
  lower(in.translation, out.translation, arena);
  lower(in.rotation, out.rotation, arena);
}
void raise(const geometry_msgs_msg_dds__Transform_& in, Transform& out) {
  raise(in.translation, out.translation);
  raise(in.rotation, out.rotation);
}
void lower(const ColorRGBA& in, std_msgs_msg_dds__ColorRGBA_& out, Arena&) {
  out.r = in.r;
  out.g = in.g;
  out.b = in.b;
  out.a = in.a;
}
void raise(const std_msgs_msg_dds__ColorRGBA_& in, ColorRGBA& out) {
  out.r = in.r;
  out.g = in.g;
  out.b = in.b;
  out.a = in.a;
}
void lower(const RegionOfInterest& in, sensor_msgs_msg_dds__RegionOfInterest_& out, Arena&) {
  out.x_offset = in.x_offset;
  out.y_offset = in.y_offset;
  out.height = in.height;
  out.width = in.width;
  out.do_rectify = in.do_rectify;
}
void raise(const sensor_msgs_msg_dds__RegionOfInterest_& in, RegionOfInterest& out) {
  out.x_offset = in.x_offset;
  out.y_offset = in.y_offset;
  out.height = in.height;
  out.width = in.width;
  out.do_rectify = in.do_rectify;
}
void lower(const CompressedImage& in, sensor_msgs_msg_dds__CompressedImage_& out, Arena& arena) {
  lower(in.header, out.header, arena);
  out.format = borrow(in.format);
  borrow(in.data, out.data);
}
void raise(const sensor_msgs_msg_dds__CompressedImage_& in, CompressedImage& out) {
  raise(in.header, out.header);
  out.format = text(in.format);
  out.data = copyOf<uint8_t>(in.data);
}
void lower(const UVCoordinate& in, visualization_msgs_msg_dds__UVCoordinate_& out, Arena&) {
  out.u = in.u;
  out.v = in.v;
}
void raise(const visualization_msgs_msg_dds__UVCoordinate_& in, UVCoordinate& out) {
  out.u = in.u;
  out.v = in.v;
}
void lower(const MeshFile& in, visualization_msgs_msg_dds__MeshFile_& out, Arena&) {
  out.filename = borrow(in.filename);
  borrow(in.data, out.data);
}
void raise(const visualization_msgs_msg_dds__MeshFile_& in, MeshFile& out) {
  out.filename = text(in.filename);
  out.data = copyOf<uint8_t>(in.data);
}

void lower(const Time& in, builtin_interfaces_msg_dds__Time_& out, Arena&) {
  out.sec = in.sec;
  out.nanosec = in.nanosec;
}
void raise(const builtin_interfaces_msg_dds__Time_& in, Time& out) {
  out.sec = in.sec;
  out.nanosec = in.nanosec;
}

void lower(const Header& in, std_msgs_msg_dds__Header_& out, Arena& arena) {
  lower(in.stamp, out.stamp, arena);
  out.frame_id = borrow(in.frame_id);
}
void raise(const std_msgs_msg_dds__Header_& in, Header& out) {
  raise(in.stamp, out.stamp);
  out.frame_id = text(in.frame_id);
}

void lower(const String& in, std_msgs_msg_dds__String_& out, Arena&) { out.data = borrow(in.data); }
void raise(const std_msgs_msg_dds__String_& in, String& out) { out.data = text(in.data); }

void lower(const Clock& in, rosgraph_msgs_msg_dds__Clock_& out, Arena& arena) {
  lower(in.clock, out.clock, arena);
}
void raise(const rosgraph_msgs_msg_dds__Clock_& in, Clock& out) { raise(in.clock, out.clock); }

void lower(const Point& in, geometry_msgs_msg_dds__Point_& out, Arena&) {
  out.x = in.x;
  out.y = in.y;
  out.z = in.z;
}
void raise(const geometry_msgs_msg_dds__Point_& in, Point& out) {
  out.x = in.x;
  out.y = in.y;
  out.z = in.z;
}

void lower(const Quaternion& in, geometry_msgs_msg_dds__Quaternion_& out, Arena&) {
  out.x = in.x;
  out.y = in.y;
  out.z = in.z;
  out.w = in.w;
}
void raise(const geometry_msgs_msg_dds__Quaternion_& in, Quaternion& out) {
  out.x = in.x;
  out.y = in.y;
  out.z = in.z;
  out.w = in.w;
}

void lower(const Pose& in, geometry_msgs_msg_dds__Pose_& out, Arena& arena) {
  lower(in.position, out.position, arena);
  lower(in.orientation, out.orientation, arena);
}
void raise(const geometry_msgs_msg_dds__Pose_& in, Pose& out) {
  raise(in.position, out.position);
  raise(in.orientation, out.orientation);
}

void lower(const PoseStamped& in, geometry_msgs_msg_dds__PoseStamped_& out, Arena& arena) {
  lower(in.header, out.header, arena);
  lower(in.pose, out.pose, arena);
}
void raise(const geometry_msgs_msg_dds__PoseStamped_& in, PoseStamped& out) {
  raise(in.header, out.header);
  raise(in.pose, out.pose);
}

void lower(const TransformStamped& in, geometry_msgs_msg_dds__TransformStamped_& out,
           Arena& arena) {
  lower(in.header, out.header, arena);
  out.child_frame_id = borrow(in.child_frame_id);
  lower(in.transform, out.transform, arena);
}
void raise(const geometry_msgs_msg_dds__TransformStamped_& in, TransformStamped& out) {
  raise(in.header, out.header);
  out.child_frame_id = text(in.child_frame_id);
  raise(in.transform, out.transform);
}

void lower(const TFMessage& in, tf2_msgs_msg_dds__TFMessage_& out, Arena& arena) {
  lowerEach(in.transforms, out.transforms, arena);
}
void raise(const tf2_msgs_msg_dds__TFMessage_& in, TFMessage& out) {
  raiseEach(in.transforms, out.transforms);
}

void lower(const Image& in, sensor_msgs_msg_dds__Image_& out, Arena& arena) {
  lower(in.header, out.header, arena);
  out.height = in.height;
  out.width = in.width;
  out.encoding = borrow(in.encoding);
  out.is_bigendian = in.is_bigendian;
  out.step = in.step;
  borrow(in.data, out.data);
}
void raise(const sensor_msgs_msg_dds__Image_& in, Image& out) {
  raise(in.header, out.header);
  out.height = in.height;
  out.width = in.width;
  out.encoding = text(in.encoding);
  out.is_bigendian = in.is_bigendian;
  out.step = in.step;
  out.data = copyOf<uint8_t>(in.data);
}

void lower(const CameraInfo& in, sensor_msgs_msg_dds__CameraInfo_& out, Arena& arena) {
  lower(in.header, out.header, arena);
  out.height = in.height;
  out.width = in.width;
  out.distortion_model = borrow(in.distortion_model);
  borrow(in.d, out.d);
  std::copy(in.k.begin(), in.k.end(), out.k);
  std::copy(in.r.begin(), in.r.end(), out.r);
  std::copy(in.p.begin(), in.p.end(), out.p);
  out.binning_x = in.binning_x;
  out.binning_y = in.binning_y;
  lower(in.roi, out.roi, arena);
}
void raise(const sensor_msgs_msg_dds__CameraInfo_& in, CameraInfo& out) {
  raise(in.header, out.header);
  out.height = in.height;
  out.width = in.width;
  out.distortion_model = text(in.distortion_model);
  out.d = copyOf<double>(in.d);
  std::copy(in.k, in.k + 9, out.k.begin());
  std::copy(in.r, in.r + 9, out.r.begin());
  std::copy(in.p, in.p + 12, out.p.begin());
  out.binning_x = in.binning_x;
  out.binning_y = in.binning_y;
  raise(in.roi, out.roi);
}

void lower(const Path& in, nav_msgs_msg_dds__Path_& out, Arena& arena) {
  lower(in.header, out.header, arena);
  lowerEach(in.poses, out.poses, arena);
}
void raise(const nav_msgs_msg_dds__Path_& in, Path& out) {
  raise(in.header, out.header);
  raiseEach(in.poses, out.poses);
}

void lower(const Marker& in, visualization_msgs_msg_dds__Marker_& out, Arena& arena) {
  lower(in.header, out.header, arena);
  out.ns = borrow(in.ns);
  out.id = in.id;
  out.type = in.type;
  out.action = in.action;
  lower(in.pose, out.pose, arena);
  lower(in.scale, out.scale, arena);
  lower(in.color, out.color, arena);
  lower(in.lifetime, out.lifetime, arena);
  out.frame_locked = in.frame_locked;
  lowerEach(in.points, out.points, arena);
  lowerEach(in.colors, out.colors, arena);
  out.texture_resource = borrow(in.texture_resource);
  lower(in.texture, out.texture, arena);
  lowerEach(in.uv_coordinates, out.uv_coordinates, arena);
  out.text = borrow(in.text);
  out.mesh_resource = borrow(in.mesh_resource);
  lower(in.mesh_file, out.mesh_file, arena);
  out.mesh_use_embedded_materials = in.mesh_use_embedded_materials;
}
void raise(const visualization_msgs_msg_dds__Marker_& in, Marker& out) {
  raise(in.header, out.header);
  out.ns = text(in.ns);
  out.id = in.id;
  out.type = in.type;
  out.action = in.action;
  raise(in.pose, out.pose);
  raise(in.scale, out.scale);
  raise(in.color, out.color);
  raise(in.lifetime, out.lifetime);
  out.frame_locked = in.frame_locked;
  raiseEach(in.points, out.points);
  raiseEach(in.colors, out.colors);
  out.texture_resource = text(in.texture_resource);
  raise(in.texture, out.texture);
  raiseEach(in.uv_coordinates, out.uv_coordinates);
  out.text = text(in.text);
  out.mesh_resource = text(in.mesh_resource);
  raise(in.mesh_file, out.mesh_file);
  out.mesh_use_embedded_materials = in.mesh_use_embedded_materials;
}

void lower(const MarkerArray& in, visualization_msgs_msg_dds__MarkerArray_& out, Arena& arena) {
  lowerEach(in.markers, out.markers, arena);
}
void raise(const visualization_msgs_msg_dds__MarkerArray_& in, MarkerArray& out) {
  raiseEach(in.markers, out.markers);
}

}  // namespace gs::protocol::ros2::idl
