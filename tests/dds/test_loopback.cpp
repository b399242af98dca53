// Publisher<T> and Subscriber<T> through Cyclone DDS between two participants of this process, on
// loopback only (config/dds/cyclonedds-loopback.xml) inside the test's own network namespace
// (tests/dds/in_netns.sh): the bytes arrive as ros2msg::encode wrote them, the QoS profiles behave
// as ROS 2's (a late subscriber gets a transient-local sample, not a volatile one), and a peer that
// sends bytes which are not the type is counted as malformed, never delivered.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>

#include "../common/own_netns.hpp"
#include "netpen/dds/endpoint.hpp"
#include "netpen/ros2msg/messages.hpp"

namespace netpen::dds {
namespace {

using namespace std::chrono_literals;
namespace rm = ros2msg;

std::string loopback_config() {
  std::ifstream in(std::string(NETPEN_CONFIG_DIR) + "/dds/cyclonedds-loopback.xml");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Takes from `sub` until `n` messages arrived or 5 s passed.
template <class T>
std::vector<T> take_n(Subscriber<T>& sub, std::size_t n) {
  std::vector<T> out;
  const auto end = std::chrono::steady_clock::now() + 5s;
  while (out.size() < n && std::chrono::steady_clock::now() < end) {
    if (sub.wait(100ms)) sub.take(out, n - out.size());
  }
  return out;
}

rm::nav_msgs::Odometry odometry() {
  rm::nav_msgs::Odometry m;
  m.header.stamp = rm::builtin_interfaces::Time::from_ns(12'345'678'901);
  m.header.frame_id = "map";
  m.child_frame_id = "base_link";
  m.pose.pose.position = {1.5, -2.25, -3.0};
  m.pose.pose.orientation = {0.0, 0.0, 0.38268343236508984, 0.9238795325112867};
  for (std::size_t i = 0; i < 36; ++i) m.pose.covariance[i] = 0.001 * static_cast<double>(i);
  m.twist.twist.linear = {0.25, 0, 0};
  return m;
}

class DdsLoopback : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!::netpen::testing_netns::only_loopback()) GTEST_SKIP() << "run through tests/dds/in_netns.sh (unshare -n)";
    a_ = std::make_unique<Participant>(ParticipantOptions{7, loopback_config()});
    b_ = std::make_unique<Participant>(ParticipantOptions{7, ""});
  }
  void TearDown() override {
    b_.reset();
    a_.reset();
  }
  std::unique_ptr<Participant> a_, b_;
};

TEST_F(DdsLoopback, OdometryArrivesAsEncoded) {
  Subscriber<rm::nav_msgs::Odometry> sub(*b_, "/netpen/estimate");
  Publisher<rm::nav_msgs::Odometry> pub(*a_, "/netpen/estimate");
  ASSERT_TRUE(pub.raw().wait_for_matched(1, 5s));
  EXPECT_EQ(pub.raw().topic(), "rt/netpen/estimate");
  const rm::nav_msgs::Odometry sent = odometry();
  pub.publish(sent);
  const auto got = take_n(sub, 1);
  ASSERT_EQ(got.size(), 1u);
  std::vector<std::uint8_t> a, b;
  rm::encode(sent, a);
  rm::encode(got[0], b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(got[0].header.frame_id, "map");
  EXPECT_DOUBLE_EQ(got[0].pose.covariance[35], 0.035);
  EXPECT_EQ(sub.stats().malformed, 0);
}

TEST_F(DdsLoopback, TransientLocalReachesALateSubscriberVolatileDoesNot) {
  Publisher<rm::std_msgs::String> latched(*a_, "/latched", ros_latched_qos());
  Publisher<rm::std_msgs::String> plain(*a_, "/plain", ros_default_qos());
  latched.publish(rm::std_msgs::String{"kept"});
  plain.publish(rm::std_msgs::String{"gone"});
  Subscriber<rm::std_msgs::String> late_latched(*b_, "/latched", ros_latched_qos());
  Subscriber<rm::std_msgs::String> late_plain(*b_, "/plain", ros_default_qos());
  const auto got = take_n(late_latched, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].data, "kept");
  ASSERT_TRUE(late_plain.raw().wait_for_matched(1, 5s));
  std::vector<rm::std_msgs::String> none;
  late_plain.wait(300ms);
  late_plain.take(none, 10);
  EXPECT_TRUE(none.empty());
}

TEST_F(DdsLoopback, MalformedSamplesAreCountedAndDropped) {
  Subscriber<rm::nav_msgs::Odometry> sub(*b_, "/netpen/estimate");
  RawWriter raw(*a_, "/netpen/estimate", "nav_msgs/msg/Odometry", ros_default_qos());
  ASSERT_TRUE(raw.wait_for_matched(1, 5s));
  std::vector<std::uint8_t> good;
  rm::encode(odometry(), good);
  const std::vector<std::uint8_t> truncated(good.begin(), good.begin() + static_cast<long>(good.size() / 2));
  const std::vector<std::uint8_t> garbage = {0xde, 0xad, 0xbe, 0xef, 0xff, 0xff, 0xff, 0x7f, 1, 2, 3};
  const std::vector<std::uint8_t> big_endian = {0x00, 0x00, 0x00, 0x00, 0, 0, 0, 0};
  raw.write(truncated);
  raw.write(garbage);
  raw.write(big_endian);
  raw.write(std::vector<std::uint8_t>{});
  raw.write(good);
  const auto got = take_n(sub, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].child_frame_id, "base_link");
  EXPECT_EQ(sub.stats().received, 5);
  EXPECT_EQ(sub.stats().malformed, 4);
  EXPECT_FALSE(sub.stats().last_error.empty());
}

}  // namespace
}  // namespace netpen::dds
