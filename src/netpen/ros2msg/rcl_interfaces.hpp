#pragma once
// rcl_interfaces/Log, the /rosout message, as ROS 2 defines it (the pattern: std_msgs.hpp).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "netpen/ros2msg/std_msgs.hpp"

namespace netpen::ros2msg {

namespace rcl_interfaces {
struct Log {
  static constexpr std::string_view kTypeName = "rcl_interfaces/msg/Log";
  static constexpr std::string_view kConstants =
      "byte DEBUG=10\n"
      "byte INFO=20\n"
      "byte WARN=30\n"
      "byte ERROR=40\n"
      "byte FATAL=50\n";
  static constexpr std::uint8_t kDebug = 10;
  static constexpr std::uint8_t kInfo = 20;
  static constexpr std::uint8_t kWarn = 30;
  static constexpr std::uint8_t kError = 40;
  static constexpr std::uint8_t kFatal = 50;
  builtin_interfaces::Time stamp;
  std::uint8_t level = 0;
  std::string name;
  std::string msg;
  std::string file;
  std::string function;
  std::uint32_t line = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("stamp", s.stamp);
    v("level", s.level);
    v("name", s.name);
    v("msg", s.msg);
    v("file", s.file);
    v("function", s.function);
    v("line", s.line);
  }
};
}  // namespace rcl_interfaces

}  // namespace netpen::ros2msg
