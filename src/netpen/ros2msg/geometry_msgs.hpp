#pragma once
// geometry_msgs, as ROS 2 common_interfaces defines it (the pattern: std_msgs.hpp).
// Vectors and poses here are in ROS frames (ENU/FLU); netpen converts at the boundary (core/frames.hpp).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "netpen/ros2msg/std_msgs.hpp"

namespace netpen::ros2msg {

namespace geometry_msgs {
struct Vector3 {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/Vector3";
  double x = 0;
  double y = 0;
  double z = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("x", s.x);
    v("y", s.y);
    v("z", s.z);
  }
};
struct Point {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/Point";
  double x = 0;
  double y = 0;
  double z = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("x", s.x);
    v("y", s.y);
    v("z", s.z);
  }
};
struct Quaternion {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/Quaternion";
  double x = 0;
  double y = 0;
  double z = 0;
  double w = 1;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("x", s.x);
    v("y", s.y);
    v("z", s.z);
    v("w", s.w);
  }
};
struct Pose {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/Pose";
  Point position;
  Quaternion orientation;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("position", s.position);
    v("orientation", s.orientation);
  }
};
struct PoseStamped {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/PoseStamped";
  std_msgs::Header header;
  Pose pose;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("pose", s.pose);
  }
};
struct PoseArray {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/PoseArray";
  std_msgs::Header header;
  std::vector<Pose> poses;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("poses", s.poses);
  }
};
struct PoseWithCovariance {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/PoseWithCovariance";
  Pose pose;
  std::array<double, 36> covariance{};
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("pose", s.pose);
    v("covariance", s.covariance);
  }
};
struct PoseWithCovarianceStamped {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/PoseWithCovarianceStamped";
  std_msgs::Header header;
  PoseWithCovariance pose;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("pose", s.pose);
  }
};
struct PointStamped {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/PointStamped";
  std_msgs::Header header;
  Point point;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("point", s.point);
  }
};
struct Vector3Stamped {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/Vector3Stamped";
  std_msgs::Header header;
  Vector3 vector;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("vector", s.vector);
  }
};
struct QuaternionStamped {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/QuaternionStamped";
  std_msgs::Header header;
  Quaternion quaternion;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("quaternion", s.quaternion);
  }
};
struct Twist {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/Twist";
  Vector3 linear;
  Vector3 angular;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("linear", s.linear);
    v("angular", s.angular);
  }
};
struct TwistStamped {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/TwistStamped";
  std_msgs::Header header;
  Twist twist;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("twist", s.twist);
  }
};
struct TwistWithCovariance {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/TwistWithCovariance";
  Twist twist;
  std::array<double, 36> covariance{};
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("twist", s.twist);
    v("covariance", s.covariance);
  }
};
struct TwistWithCovarianceStamped {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/TwistWithCovarianceStamped";
  std_msgs::Header header;
  TwistWithCovariance twist;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("twist", s.twist);
  }
};
struct Accel {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/Accel";
  Vector3 linear;
  Vector3 angular;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("linear", s.linear);
    v("angular", s.angular);
  }
};
struct Transform {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/Transform";
  Vector3 translation;
  Quaternion rotation;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("translation", s.translation);
    v("rotation", s.rotation);
  }
};
struct TransformStamped {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/TransformStamped";
  std_msgs::Header header;
  std::string child_frame_id;
  Transform transform;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("child_frame_id", s.child_frame_id);
    v("transform", s.transform);
  }
};
struct Wrench {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/Wrench";
  Vector3 force;
  Vector3 torque;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("force", s.force);
    v("torque", s.torque);
  }
};
struct WrenchStamped {
  static constexpr std::string_view kTypeName = "geometry_msgs/msg/WrenchStamped";
  std_msgs::Header header;
  Wrench wrench;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("wrench", s.wrench);
  }
};
}  // namespace geometry_msgs

}  // namespace netpen::ros2msg
