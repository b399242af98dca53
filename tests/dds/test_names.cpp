// rmw_cyclonedds's names on the wire: rt/ + the ROS topic, pkg::msg::dds_::Type_.
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

#include "netpen/dds/names.hpp"
#include "netpen/dds/participant.hpp"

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

namespace netpen::dds {
namespace {

TEST(DdsConfig, ExplicitFileWinsThenTheEnvironmentThenLoopback) {
  const std::string loopback = std::string(NETPEN_CONFIG_DIR) + "/dds/cyclonedds-loopback.xml";
  const std::string uri = "file://" + std::filesystem::absolute(loopback).lexically_normal().string();
  EXPECT_EQ(choose_config(loopback, "file:///somewhere/else.xml", "/nonexistent.xml"), uri);
  EXPECT_EQ(choose_config("", "file:///somewhere/else.xml", loopback), "");  // Cyclone reads CYCLONEDDS_URI
  EXPECT_EQ(choose_config("", "", loopback), uri);
  EXPECT_EQ(choose_config("", nullptr, loopback), uri);
  EXPECT_THROW(choose_config("/nonexistent/dds.xml", nullptr, loopback), std::invalid_argument);
  EXPECT_THROW(choose_config("", nullptr, "/nonexistent/dds.xml"), std::invalid_argument);
}

TEST(DdsConfig, DomainIdFromTheOptionElseRosDomainIdElseZero) {
  EXPECT_EQ(choose_domain_id(std::nullopt, nullptr), 0u);
  EXPECT_EQ(choose_domain_id(std::nullopt, ""), 0u);
  EXPECT_EQ(choose_domain_id(std::nullopt, "42"), 42u);
  EXPECT_EQ(choose_domain_id(7, "42"), 7u);
  EXPECT_EQ(choose_domain_id(232, nullptr), 232u);
  for (const char* bad : {"x", "4 2", "-1", "233", "12abc", "99999999999999999999"}) {
    EXPECT_THROW(choose_domain_id(std::nullopt, bad), std::invalid_argument) << bad;
  }
  EXPECT_THROW(choose_domain_id(233, nullptr), std::invalid_argument);
  EXPECT_THROW(choose_domain_id(-1, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace netpen::dds
