#pragma once
// builtin_interfaces and std_msgs, as ROS 2 (rcl_interfaces, common_interfaces) defines them.
//
// The pattern of every message type in this module: a plain struct whose members are the message's
// fields in order, with ROS's types (intN/uintN -> std::intN_t/uintN_t, float32/float64 -> float/double,
// string -> std::string, T[] -> std::vector<T>, T[N] -> std::array<T, N>), kTypeName ("pkg/msg/Type"),
// optional kConstants (the constant lines of the definition) and a static fields(self, visit) that
// calls visit(name, member) for each field in order (visit(name, member, kByte) for a `byte` field).
// cdr.hpp and schema.hpp do the rest.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "netpen/ros2msg/cdr.hpp"

namespace netpen::ros2msg {

namespace builtin_interfaces {
struct Time {
  static constexpr std::string_view kTypeName = "builtin_interfaces/msg/Time";
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("sec", s.sec);
    v("nanosec", s.nanosec);
  }
  // From nanoseconds since the epoch (or since the start of a simulation).
  static Time from_ns(std::int64_t ns) {
    std::int64_t sec = ns / 1'000'000'000;
    std::int64_t rem = ns % 1'000'000'000;
    if (rem < 0) {
      rem += 1'000'000'000;
      --sec;
    }
    return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(rem)};
  }
};
struct Duration {
  static constexpr std::string_view kTypeName = "builtin_interfaces/msg/Duration";
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("sec", s.sec);
    v("nanosec", s.nanosec);
  }
};
}  // namespace builtin_interfaces

namespace std_msgs {
struct Header {
  static constexpr std::string_view kTypeName = "std_msgs/msg/Header";
  builtin_interfaces::Time stamp;
  std::string frame_id;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("stamp", s.stamp);
    v("frame_id", s.frame_id);
  }
};
struct String {
  static constexpr std::string_view kTypeName = "std_msgs/msg/String";
  std::string data;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("data", s.data);
  }
};
struct Bool {
  static constexpr std::string_view kTypeName = "std_msgs/msg/Bool";
  bool data = false;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("data", s.data);
  }
};
struct Float32 {
  static constexpr std::string_view kTypeName = "std_msgs/msg/Float32";
  float data = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("data", s.data);
  }
};
struct Float64 {
  static constexpr std::string_view kTypeName = "std_msgs/msg/Float64";
  double data = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("data", s.data);
  }
};
struct Int32 {
  static constexpr std::string_view kTypeName = "std_msgs/msg/Int32";
  std::int32_t data = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("data", s.data);
  }
};
struct UInt32 {
  static constexpr std::string_view kTypeName = "std_msgs/msg/UInt32";
  std::uint32_t data = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("data", s.data);
  }
};
struct ColorRGBA {
  static constexpr std::string_view kTypeName = "std_msgs/msg/ColorRGBA";
  float r = 0, g = 0, b = 0, a = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("r", s.r);
    v("g", s.g);
    v("b", s.b);
    v("a", s.a);
  }
};
struct MultiArrayDimension {
  static constexpr std::string_view kTypeName = "std_msgs/msg/MultiArrayDimension";
  std::string label;
  std::uint32_t size = 0;
  std::uint32_t stride = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("label", s.label);
    v("size", s.size);
    v("stride", s.stride);
  }
};
struct MultiArrayLayout {
  static constexpr std::string_view kTypeName = "std_msgs/msg/MultiArrayLayout";
  std::vector<MultiArrayDimension> dim;
  std::uint32_t data_offset = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("dim", s.dim);
    v("data_offset", s.data_offset);
  }
};
struct Float32MultiArray {
  static constexpr std::string_view kTypeName = "std_msgs/msg/Float32MultiArray";
  MultiArrayLayout layout;
  std::vector<float> data;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("layout", s.layout);
    v("data", s.data);
  }
};
struct Float64MultiArray {
  static constexpr std::string_view kTypeName = "std_msgs/msg/Float64MultiArray";
  MultiArrayLayout layout;
  std::vector<double> data;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("layout", s.layout);
    v("data", s.data);
  }
};
}  // namespace std_msgs

}  // namespace netpen::ros2msg
