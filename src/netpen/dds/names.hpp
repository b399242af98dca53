#pragma once
// rmw_cyclonedds_cpp's naming on the wire: a ROS topic "/a/b" is the DDS topic "rt/a/b", a ROS type
// "pkg/msg/Type" is the DDS type "pkg::msg::dds_::Type_". Pure string functions.
#include <string>
#include <string_view>

namespace netpen::dds {

// "/netpen/estimate" -> "rt/netpen/estimate". Throws std::invalid_argument for a name ROS 2 rejects
// here (empty, not absolute, "//", a trailing "/", or a character outside [A-Za-z0-9_/]).
std::string dds_topic_name(std::string_view ros_topic);

// "nav_msgs/msg/Odometry" -> "nav_msgs::msg::dds_::Odometry_". Throws std::invalid_argument unless
// the name has exactly the three parts pkg/msg/Type.
std::string dds_type_name(std::string_view ros_type);

}  // namespace netpen::dds
