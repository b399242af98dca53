// rmw_cyclonedds's names on the wire: rt/ + the ROS topic, pkg::msg::dds_::Type_.
#include <gtest/gtest.h>

#include <stdexcept>

#include "netpen/dds/names.hpp"

namespace netpen::dds {
namespace {

TEST(DdsNames, TopicsArePrefixedWithRt) {
  EXPECT_EQ(dds_topic_name("/tf"), "rt/tf");
  EXPECT_EQ(dds_topic_name("/netpen/localizer/pose"), "rt/netpen/localizer/pose");
  for (const char* bad : {"", "/", "tf", "/a//b", "/a/", "/a b", "/a-b"}) {
    EXPECT_THROW(dds_topic_name(bad), std::invalid_argument) << bad;
  }
}

TEST(DdsNames, TypesAreInTheDdsSubnamespaceWithATrailingUnderscore) {
  EXPECT_EQ(dds_type_name("nav_msgs/msg/Odometry"), "nav_msgs::msg::dds_::Odometry_");
  EXPECT_EQ(dds_type_name("tf2_msgs/msg/TFMessage"), "tf2_msgs::msg::dds_::TFMessage_");
  for (const char* bad : {"", "Odometry", "nav_msgs/Odometry", "/msg/Odometry", "nav_msgs//Odometry", "nav_msgs/msg/",
                          "a/b/c/d"}) {
    EXPECT_THROW(dds_type_name(bad), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace netpen::dds
