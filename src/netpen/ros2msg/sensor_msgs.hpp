#pragma once
// sensor_msgs, as ROS 2 common_interfaces defines it (the pattern: std_msgs.hpp).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "netpen/ros2msg/geometry_msgs.hpp"

namespace netpen::ros2msg {

namespace sensor_msgs {
struct RegionOfInterest {
  static constexpr std::string_view kTypeName = "sensor_msgs/msg/RegionOfInterest";
  std::uint32_t x_offset = 0;
  std::uint32_t y_offset = 0;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  bool do_rectify = false;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("x_offset", s.x_offset);
    v("y_offset", s.y_offset);
    v("height", s.height);
    v("width", s.width);
    v("do_rectify", s.do_rectify);
  }
};
struct CameraInfo {
  static constexpr std::string_view kTypeName = "sensor_msgs/msg/CameraInfo";
  std_msgs::Header header;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::string distortion_model;
  std::vector<double> d;
  std::array<double, 9> k{};
  std::array<double, 9> r{};
  std::array<double, 12> p{};
  std::uint32_t binning_x = 0;
  std::uint32_t binning_y = 0;
  RegionOfInterest roi;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("height", s.height);
    v("width", s.width);
    v("distortion_model", s.distortion_model);
    v("d", s.d);
    v("k", s.k);
    v("r", s.r);
    v("p", s.p);
    v("binning_x", s.binning_x);
    v("binning_y", s.binning_y);
    v("roi", s.roi);
  }
};
struct Image {
  static constexpr std::string_view kTypeName = "sensor_msgs/msg/Image";
  std_msgs::Header header;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::string encoding;
  std::uint8_t is_bigendian = 0;
  std::uint32_t step = 0;
  std::vector<std::uint8_t> data;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("height", s.height);
    v("width", s.width);
    v("encoding", s.encoding);
    v("is_bigendian", s.is_bigendian);
    v("step", s.step);
    v("data", s.data);
  }
};
struct CompressedImage {
  static constexpr std::string_view kTypeName = "sensor_msgs/msg/CompressedImage";
  std_msgs::Header header;
  std::string format;
  std::vector<std::uint8_t> data;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("format", s.format);
    v("data", s.data);
  }
};
struct Imu {
  static constexpr std::string_view kTypeName = "sensor_msgs/msg/Imu";
  std_msgs::Header header;
  geometry_msgs::Quaternion orientation;
  std::array<double, 9> orientation_covariance{};
  geometry_msgs::Vector3 angular_velocity;
  std::array<double, 9> angular_velocity_covariance{};
  geometry_msgs::Vector3 linear_acceleration;
  std::array<double, 9> linear_acceleration_covariance{};
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("orientation", s.orientation);
    v("orientation_covariance", s.orientation_covariance);
    v("angular_velocity", s.angular_velocity);
    v("angular_velocity_covariance", s.angular_velocity_covariance);
    v("linear_acceleration", s.linear_acceleration);
    v("linear_acceleration_covariance", s.linear_acceleration_covariance);
  }
};
struct FluidPressure {
  static constexpr std::string_view kTypeName = "sensor_msgs/msg/FluidPressure";
  std_msgs::Header header;
  double fluid_pressure = 0;
  double variance = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("fluid_pressure", s.fluid_pressure);
    v("variance", s.variance);
  }
};
struct Temperature {
  static constexpr std::string_view kTypeName = "sensor_msgs/msg/Temperature";
  std_msgs::Header header;
  double temperature = 0;
  double variance = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("temperature", s.temperature);
    v("variance", s.variance);
  }
};
struct MagneticField {
  static constexpr std::string_view kTypeName = "sensor_msgs/msg/MagneticField";
  std_msgs::Header header;
  geometry_msgs::Vector3 magnetic_field;
  std::array<double, 9> magnetic_field_covariance{};
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("magnetic_field", s.magnetic_field);
    v("magnetic_field_covariance", s.magnetic_field_covariance);
  }
};
}  // namespace sensor_msgs

}  // namespace netpen::ros2msg
