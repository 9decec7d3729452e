#pragma once
// ROS 2 messages gsd reads and writes on the ROS 2 wire (issue 24), as plain C++ values. Field
// names, types and order follow the public .msg definitions (Humble; the same fields in Iron
// and Jazzy); idl/ros2_messages.idl is their DDS form. Defaults are ROS's (a Quaternion is the
// identity), and every field crosses the wire, since idlc's C mapping has no defaults.
// Units and frames are ROS's: metres, seconds + nanoseconds, REP-103 (the station's world
// frame is `map`, ENU).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace gs::protocol::ros2 {

struct Time {  // builtin_interfaces/Time
  int32_t sec = 0;
  uint32_t nanosec = 0;
  friend bool operator==(const Time&, const Time&) = default;
};

struct Duration {  // builtin_interfaces/Duration
  int32_t sec = 0;
  uint32_t nanosec = 0;
  friend bool operator==(const Duration&, const Duration&) = default;
};

struct Header {  // std_msgs/Header
  Time stamp;
  std::string frame_id;
  friend bool operator==(const Header&, const Header&) = default;
};

struct String {  // std_msgs/String
  std::string data;
  friend bool operator==(const String&, const String&) = default;
};

struct Clock {  // rosgraph_msgs/Clock: sim time, on /clock
  Time clock;
  friend bool operator==(const Clock&, const Clock&) = default;
};

struct ColorRGBA {  // std_msgs/ColorRGBA
  float r = 0.0f, g = 0.0f, b = 0.0f, a = 0.0f;
  friend bool operator==(const ColorRGBA&, const ColorRGBA&) = default;
};

struct Point {  // geometry_msgs/Point
  double x = 0.0, y = 0.0, z = 0.0;
  friend bool operator==(const Point&, const Point&) = default;
};

struct Vector3 {  // geometry_msgs/Vector3
  double x = 0.0, y = 0.0, z = 0.0;
  friend bool operator==(const Vector3&, const Vector3&) = default;
};

struct Quaternion {  // geometry_msgs/Quaternion
  double x = 0.0, y = 0.0, z = 0.0, w = 1.0;
  friend bool operator==(const Quaternion&, const Quaternion&) = default;
};

struct Pose {  // geometry_msgs/Pose
  Point position;
  Quaternion orientation;
  friend bool operator==(const Pose&, const Pose&) = default;
};

struct PoseStamped {  // geometry_msgs/PoseStamped
  Header header;
  Pose pose;
  friend bool operator==(const PoseStamped&, const PoseStamped&) = default;
};

struct Transform {  // geometry_msgs/Transform
  Vector3 translation;
  Quaternion rotation;
  friend bool operator==(const Transform&, const Transform&) = default;
};

struct TransformStamped {  // geometry_msgs/TransformStamped
  Header header;
  std::string child_frame_id;
  Transform transform;
  friend bool operator==(const TransformStamped&, const TransformStamped&) = default;
};

struct TFMessage {  // tf2_msgs/TFMessage
  std::vector<TransformStamped> transforms;
  friend bool operator==(const TFMessage&, const TFMessage&) = default;
};

struct Image {  // sensor_msgs/Image
  Header header;
  uint32_t height = 0;
  uint32_t width = 0;
  std::string encoding;  // gsd reads "16UC1" (mm) and "32FC1" (m)
  uint8_t is_bigendian = 0;
  uint32_t step = 0;  // bytes per row
  std::vector<uint8_t> data;
  friend bool operator==(const Image&, const Image&) = default;
};

struct RegionOfInterest {  // sensor_msgs/RegionOfInterest
  uint32_t x_offset = 0, y_offset = 0, height = 0, width = 0;
  bool do_rectify = false;
  friend bool operator==(const RegionOfInterest&, const RegionOfInterest&) = default;
};

struct CameraInfo {  // sensor_msgs/CameraInfo
  Header header;
  uint32_t height = 0;
  uint32_t width = 0;
  std::string distortion_model;
  std::vector<double> d;
  std::array<double, 9> k{};   // row-major intrinsics [fx 0 cx; 0 fy cy; 0 0 1]
  std::array<double, 9> r{};   // rectification rotation
  std::array<double, 12> p{};  // row-major 3x4 projection
  uint32_t binning_x = 0;
  uint32_t binning_y = 0;
  RegionOfInterest roi;
  friend bool operator==(const CameraInfo&, const CameraInfo&) = default;
};

struct CompressedImage {  // sensor_msgs/CompressedImage
  Header header;
  std::string format;
  std::vector<uint8_t> data;
  friend bool operator==(const CompressedImage&, const CompressedImage&) = default;
};

struct Path {  // nav_msgs/Path
  Header header;
  std::vector<PoseStamped> poses;
  friend bool operator==(const Path&, const Path&) = default;
};

struct UVCoordinate {  // visualization_msgs/UVCoordinate
  float u = 0.0f, v = 0.0f;
  friend bool operator==(const UVCoordinate&, const UVCoordinate&) = default;
};

struct MeshFile {  // visualization_msgs/MeshFile
  std::string filename;
  std::vector<uint8_t> data;
  friend bool operator==(const MeshFile&, const MeshFile&) = default;
};

struct Marker {  // visualization_msgs/Marker
  static constexpr int32_t kPoints = 8;
  static constexpr int32_t kTriangleList = 11;
  static constexpr int32_t kAdd = 0;
  static constexpr int32_t kDelete = 2;
  static constexpr int32_t kDeleteAll = 3;

  Header header;
  std::string ns;
  int32_t id = 0;
  int32_t type = 0;
  int32_t action = kAdd;
  Pose pose;
  Vector3 scale;
  ColorRGBA color;
  Duration lifetime;  // 0 = forever
  bool frame_locked = false;
  std::vector<Point> points;
  std::vector<ColorRGBA> colors;
  std::string texture_resource;
  CompressedImage texture;
  std::vector<UVCoordinate> uv_coordinates;
  std::string text;
  std::string mesh_resource;
  MeshFile mesh_file;
  bool mesh_use_embedded_materials = false;
  friend bool operator==(const Marker&, const Marker&) = default;
};

struct MarkerArray {  // visualization_msgs/MarkerArray
  std::vector<Marker> markers;
  friend bool operator==(const MarkerArray&, const MarkerArray&) = default;
};

}  // namespace gs::protocol::ros2
