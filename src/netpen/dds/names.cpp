#include "netpen/dds/names.hpp"

#include <stdexcept>

namespace netpen::dds {

namespace {
bool name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}
}  // namespace

std::string dds_topic_name(std::string_view t) {
  const std::string quoted = "ROS topic \"" + std::string(t) + "\"";
  if (t.size() < 2 || t.front() != '/') throw std::invalid_argument(quoted + ": must be absolute (start with /) and not empty");
  if (t.back() == '/') throw std::invalid_argument(quoted + ": ends with /");
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (t[i] == '/' && t[i - 1] == '/') throw std::invalid_argument(quoted + ": has an empty part (//)");
    if (t[i] != '/' && !name_char(t[i])) throw std::invalid_argument(quoted + ": character '" + std::string(1, t[i]) + "' is not allowed");
  }
  return "rt" + std::string(t);
}

std::string dds_type_name(std::string_view ros_type) {
  const std::size_t a = ros_type.find('/');
  const std::size_t b = a == std::string_view::npos ? a : ros_type.find('/', a + 1);
  if (a == 0 || b == std::string_view::npos || b == a + 1 || b + 1 >= ros_type.size() ||
      ros_type.find('/', b + 1) != std::string_view::npos) {
    throw std::invalid_argument("ROS type \"" + std::string(ros_type) + "\": expected pkg/msg/Type");
  }
  return std::string(ros_type.substr(0, a)) + "::" + std::string(ros_type.substr(a + 1, b - a - 1)) + "::dds_::" +
         std::string(ros_type.substr(b + 1)) + "_";
}

}  // namespace netpen::dds
