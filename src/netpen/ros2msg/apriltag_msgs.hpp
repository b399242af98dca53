#pragma once
// apriltag_msgs, the ROS 2 package of christianrauch/apriltag_ros (github.com/christianrauch/apriltag_msgs,
// the detections the ROS 2 `apriltag_ros` node publishes; the pattern: std_msgs.hpp). Pixel
// coordinates in apriltag_msgs/Point (x, y only; not geometry_msgs/Point). Corners in libapriltag's
// order (counter-clockwise on screen from the tag's bottom-left).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "netpen/ros2msg/std_msgs.hpp"

namespace netpen::ros2msg {

namespace apriltag_msgs {
struct Point {
  static constexpr std::string_view kTypeName = "apriltag_msgs/msg/Point";
  double x = 0;
  double y = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("x", s.x);
    v("y", s.y);
  }
};
struct AprilTagDetection {
  static constexpr std::string_view kTypeName = "apriltag_msgs/msg/AprilTagDetection";
  std::string family;
  std::int32_t id = 0;
  std::int32_t hamming = 0;
  float goodness = 0;
  float decision_margin = 0;
  Point centre;
  std::array<Point, 4> corners{};
  std::array<double, 9> homography{};  // 3x3 row-major
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("family", s.family);
    v("id", s.id);
    v("hamming", s.hamming);
    v("goodness", s.goodness);
    v("decision_margin", s.decision_margin);
    v("centre", s.centre);
    v("corners", s.corners);
    v("homography", s.homography);
  }
};
struct AprilTagDetectionArray {
  static constexpr std::string_view kTypeName = "apriltag_msgs/msg/AprilTagDetectionArray";
  std_msgs::Header header;
  std::vector<AprilTagDetection> detections;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("detections", s.detections);
  }
};
}  // namespace apriltag_msgs

}  // namespace netpen::ros2msg
