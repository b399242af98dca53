#pragma once
// diagnostic_msgs, as ROS 2 common_interfaces defines it (the pattern: std_msgs.hpp).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "netpen/ros2msg/std_msgs.hpp"

namespace netpen::ros2msg {

namespace diagnostic_msgs {
struct KeyValue {
  static constexpr std::string_view kTypeName = "diagnostic_msgs/msg/KeyValue";
  std::string key;
  std::string value;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("key", s.key);
    v("value", s.value);
  }
};
struct DiagnosticStatus {
  static constexpr std::string_view kTypeName = "diagnostic_msgs/msg/DiagnosticStatus";
  static constexpr std::string_view kConstants =
      "byte OK=0\n"
      "byte WARN=1\n"
      "byte ERROR=2\n"
      "byte STALE=3\n";
  static constexpr std::uint8_t kOk = 0;
  static constexpr std::uint8_t kWarn = 1;
  static constexpr std::uint8_t kError = 2;
  static constexpr std::uint8_t kStale = 3;
  std::uint8_t level = 0;
  std::string name;
  std::string message;
  std::string hardware_id;
  std::vector<KeyValue> values;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("level", s.level, kByte);
    v("name", s.name);
    v("message", s.message);
    v("hardware_id", s.hardware_id);
    v("values", s.values);
  }
};
struct DiagnosticArray {
  static constexpr std::string_view kTypeName = "diagnostic_msgs/msg/DiagnosticArray";
  std_msgs::Header header;
  std::vector<DiagnosticStatus> status;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("status", s.status);
  }
};
}  // namespace diagnostic_msgs

}  // namespace netpen::ros2msg
