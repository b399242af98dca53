#pragma once
// nav_msgs (common_interfaces) and tf2_msgs (geometry2), as ROS 2 defines them (the pattern: std_msgs.hpp).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "netpen/ros2msg/geometry_msgs.hpp"

namespace netpen::ros2msg {

namespace nav_msgs {
struct Odometry {
  static constexpr std::string_view kTypeName = "nav_msgs/msg/Odometry";
  std_msgs::Header header;
  std::string child_frame_id;
  geometry_msgs::PoseWithCovariance pose;
  geometry_msgs::TwistWithCovariance twist;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("child_frame_id", s.child_frame_id);
    v("pose", s.pose);
    v("twist", s.twist);
  }
};
struct Path {
  static constexpr std::string_view kTypeName = "nav_msgs/msg/Path";
  std_msgs::Header header;
  std::vector<geometry_msgs::PoseStamped> poses;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("poses", s.poses);
  }
};
}  // namespace nav_msgs

namespace tf2_msgs {
struct TFMessage {
  static constexpr std::string_view kTypeName = "tf2_msgs/msg/TFMessage";
  std::vector<geometry_msgs::TransformStamped> transforms;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("transforms", s.transforms);
  }
};
}  // namespace tf2_msgs

}  // namespace netpen::ros2msg
