#pragma once
// visualization_msgs, as ROS 2 common_interfaces defines it (Jazzy: Marker has ARROW_STRIP, textures and
// embedded meshes; Humble's Marker is the same on the wire, without the ARROW_STRIP constant). The pattern:
// std_msgs.hpp.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "netpen/ros2msg/sensor_msgs.hpp"

namespace netpen::ros2msg {

namespace visualization_msgs {
struct UVCoordinate {
  static constexpr std::string_view kTypeName = "visualization_msgs/msg/UVCoordinate";
  float u = 0;
  float v = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("u", s.u);
    v("v", s.v);
  }
};
struct MeshFile {
  static constexpr std::string_view kTypeName = "visualization_msgs/msg/MeshFile";
  std::string filename;
  std::vector<std::uint8_t> data;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("filename", s.filename);
    v("data", s.data);
  }
};
struct Marker {
  static constexpr std::string_view kTypeName = "visualization_msgs/msg/Marker";
  static constexpr std::string_view kConstants =
      "int32 ARROW=0\n"
      "int32 CUBE=1\n"
      "int32 SPHERE=2\n"
      "int32 CYLINDER=3\n"
      "int32 LINE_STRIP=4\n"
      "int32 LINE_LIST=5\n"
      "int32 CUBE_LIST=6\n"
      "int32 SPHERE_LIST=7\n"
      "int32 POINTS=8\n"
      "int32 TEXT_VIEW_FACING=9\n"
      "int32 MESH_RESOURCE=10\n"
      "int32 TRIANGLE_LIST=11\n"
      "int32 ARROW_STRIP=12\n"
      "int32 ADD=0\n"
      "int32 MODIFY=0\n"
      "int32 DELETE=2\n"
      "int32 DELETEALL=3\n";
  static constexpr std::int32_t kArrow = 0;
  static constexpr std::int32_t kCube = 1;
  static constexpr std::int32_t kSphere = 2;
  static constexpr std::int32_t kCylinder = 3;
  static constexpr std::int32_t kLineStrip = 4;
  static constexpr std::int32_t kLineList = 5;
  static constexpr std::int32_t kCubeList = 6;
  static constexpr std::int32_t kSphereList = 7;
  static constexpr std::int32_t kPoints = 8;
  static constexpr std::int32_t kTextViewFacing = 9;
  static constexpr std::int32_t kMeshResource = 10;
  static constexpr std::int32_t kTriangleList = 11;
  static constexpr std::int32_t kArrowStrip = 12;
  static constexpr std::int32_t kAdd = 0;
  static constexpr std::int32_t kModify = 0;
  static constexpr std::int32_t kDelete = 2;
  static constexpr std::int32_t kDeleteall = 3;
  std_msgs::Header header;
  std::string ns;
  std::int32_t id = 0;
  std::int32_t type = 0;
  std::int32_t action = 0;
  geometry_msgs::Pose pose;
  geometry_msgs::Vector3 scale;
  std_msgs::ColorRGBA color;
  builtin_interfaces::Duration lifetime;
  bool frame_locked = false;
  std::vector<geometry_msgs::Point> points;
  std::vector<std_msgs::ColorRGBA> colors;
  std::string texture_resource;
  sensor_msgs::CompressedImage texture;
  std::vector<UVCoordinate> uv_coordinates;
  std::string text;
  std::string mesh_resource;
  MeshFile mesh_file;
  bool mesh_use_embedded_materials = false;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("ns", s.ns);
    v("id", s.id);
    v("type", s.type);
    v("action", s.action);
    v("pose", s.pose);
    v("scale", s.scale);
    v("color", s.color);
    v("lifetime", s.lifetime);
    v("frame_locked", s.frame_locked);
    v("points", s.points);
    v("colors", s.colors);
    v("texture_resource", s.texture_resource);
    v("texture", s.texture);
    v("uv_coordinates", s.uv_coordinates);
    v("text", s.text);
    v("mesh_resource", s.mesh_resource);
    v("mesh_file", s.mesh_file);
    v("mesh_use_embedded_materials", s.mesh_use_embedded_materials);
  }
};
struct MarkerArray {
  static constexpr std::string_view kTypeName = "visualization_msgs/msg/MarkerArray";
  std::vector<Marker> markers;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("markers", s.markers);
  }
};
}  // namespace visualization_msgs

}  // namespace netpen::ros2msg
