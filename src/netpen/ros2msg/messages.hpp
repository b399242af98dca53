#pragma once
// Every ROS 2 message type netpen defines, and a way to visit them all by type (for tools that pick a
// decoder by schema name, and for the tests that check each type against real data).
#include "netpen/ros2msg/apriltag_msgs.hpp"
#include "netpen/ros2msg/cdr.hpp"
#include "netpen/ros2msg/diagnostic_msgs.hpp"
#include "netpen/ros2msg/geometry_msgs.hpp"
#include "netpen/ros2msg/nav_msgs.hpp"
#include "netpen/ros2msg/rcl_interfaces.hpp"
#include "netpen/ros2msg/rosgraph_msgs.hpp"
#include "netpen/ros2msg/schema.hpp"
#include "netpen/ros2msg/sensor_msgs.hpp"
#include "netpen/ros2msg/std_msgs.hpp"
#include "netpen/ros2msg/visualization_msgs.hpp"

namespace netpen::ros2msg {

template <class... T>
struct TypeList {};

using AllMessageTypes = TypeList<
    builtin_interfaces::Time, builtin_interfaces::Duration,
    std_msgs::Header, std_msgs::String, std_msgs::Bool, std_msgs::Float32, std_msgs::Float64, std_msgs::Int32,
    std_msgs::UInt32, std_msgs::ColorRGBA, std_msgs::MultiArrayDimension, std_msgs::MultiArrayLayout,
    std_msgs::Float32MultiArray, std_msgs::Float64MultiArray,
    geometry_msgs::Vector3, geometry_msgs::Point, geometry_msgs::Quaternion, geometry_msgs::Pose,
    geometry_msgs::PoseStamped, geometry_msgs::PoseArray, geometry_msgs::PoseWithCovariance,
    geometry_msgs::PoseWithCovarianceStamped, geometry_msgs::PointStamped, geometry_msgs::Vector3Stamped,
    geometry_msgs::QuaternionStamped, geometry_msgs::Twist, geometry_msgs::TwistStamped,
    geometry_msgs::TwistWithCovariance, geometry_msgs::TwistWithCovarianceStamped, geometry_msgs::Accel,
    geometry_msgs::Transform, geometry_msgs::TransformStamped, geometry_msgs::Wrench, geometry_msgs::WrenchStamped,
    sensor_msgs::RegionOfInterest, sensor_msgs::CameraInfo, sensor_msgs::Image, sensor_msgs::CompressedImage,
    sensor_msgs::Imu, sensor_msgs::FluidPressure, sensor_msgs::Temperature, sensor_msgs::MagneticField,
    nav_msgs::Odometry, nav_msgs::Path, tf2_msgs::TFMessage,
    visualization_msgs::UVCoordinate, visualization_msgs::MeshFile, visualization_msgs::Marker,
    visualization_msgs::MarkerArray,
    diagnostic_msgs::KeyValue, diagnostic_msgs::DiagnosticStatus, diagnostic_msgs::DiagnosticArray,
    rcl_interfaces::Log,
    apriltag_msgs::Point, apriltag_msgs::AprilTagDetection, apriltag_msgs::AprilTagDetectionArray,
    rosgraph_msgs::Clock>;

// Calls f.template operator()<T>() for each type T in the list, in order.
template <class F, class... T>
void for_each_type(TypeList<T...>, F&& f) {
  (f.template operator()<T>(), ...);
}
template <class F>
void for_each_message_type(F&& f) {
  for_each_type(AllMessageTypes{}, f);
}

}  // namespace netpen::ros2msg
