#pragma once
// rosgraph_msgs (rcl_interfaces): the simulated clock that nodes with use_sim_time follow.
#include "netpen/ros2msg/std_msgs.hpp"

namespace netpen::ros2msg::rosgraph_msgs {

struct Clock {
  static constexpr std::string_view kTypeName = "rosgraph_msgs/msg/Clock";
  builtin_interfaces::Time clock;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("clock", s.clock);
  }
};

}  // namespace netpen::ros2msg::rosgraph_msgs
