// RosRunLog into a sink that keeps what it is given: the IMU and depth topics (the DDS-only ones) carry
// the sample as measured and the pressure of the water column above the sensor; static topics are
// marked latched (TRANSIENT_LOCAL on DDS) and the per-step ones are not; every message is the CDR of
// its type.
#include <gtest/gtest.h>

#include <map>
#include <vector>

#include "netpen/ros2msg/messages.hpp"
#include "netpen/rosbridge/run_log.hpp"

namespace netpen::rosbridge {
namespace {

struct Kept {
  std::string type;
  bool latched = false;
  std::vector<std::vector<std::uint8_t>> messages;
};

class KeepingSink final : public TopicSink {
 public:
  void write(const Topic& topic, std::span<const std::uint8_t> cdr, Time) override {
    Kept& k = topics[std::string(topic.name)];
    k.type = topic.type;
    k.latched = topic.latched;
    k.messages.emplace_back(cdr.begin(), cdr.end());
  }
  std::map<std::string, Kept> topics;
};

template <class T>
T decoded(const std::vector<std::uint8_t>& bytes) {
  T m{};
  const auto st = ros2msg::decode(bytes, m);
  EXPECT_TRUE(st) << st.message();
  return m;
}

TEST(RosRunLog, ImuIsPublishedAsMeasuredInTheImuFrame) {
  KeepingSink sink;
  RosRunLog log(McapScene{}, RunTopicOptions{}, sink);
  ImuSample s;
  s.stamp = 1'250'000'000;
  s.gyro_rad_s = {0.01, -0.02, 0.3};
  s.accel_m_s2 = {0.1, 0.2, -9.81};
  log.write_imu(s);
  ASSERT_EQ(sink.topics.count("/imu/data"), 1u);
  const Kept& k = sink.topics["/imu/data"];
  EXPECT_EQ(k.type, "sensor_msgs/msg/Imu");
  EXPECT_FALSE(k.latched);
  const auto m = decoded<ros2msg::sensor_msgs::Imu>(k.messages.at(0));
  EXPECT_EQ(m.header.frame_id, "imu");
  EXPECT_EQ(m.header.stamp.sec, 1);
  EXPECT_EQ(m.header.stamp.nanosec, 250'000'000u);
  EXPECT_EQ(m.orientation_covariance[0], -1.0);  // orientation not provided
  EXPECT_DOUBLE_EQ(m.angular_velocity.z, 0.3);
  EXPECT_DOUBLE_EQ(m.linear_acceleration.z, -9.81);
  EXPECT_DOUBLE_EQ(m.linear_acceleration.y, 0.2);
}

TEST(RosRunLog, DepthIsPublishedAsThePressureOfTheWaterAbove) {
  KeepingSink sink;
  RunTopicOptions o;
  o.water_density_kg_m3 = 1025.0;
  o.surface_pressure_pa = 100000.0;
  RosRunLog log(McapScene{}, o, sink);
  log.write_depth(DepthSample{0, 0.0});
  log.write_depth(DepthSample{1, 2.0});
  const Kept& k = sink.topics.at("/pressure");
  EXPECT_EQ(k.type, "sensor_msgs/msg/FluidPressure");
  const auto surface = decoded<ros2msg::sensor_msgs::FluidPressure>(k.messages.at(0));
  const auto deep = decoded<ros2msg::sensor_msgs::FluidPressure>(k.messages.at(1));
  EXPECT_EQ(surface.header.frame_id, "depth");
  EXPECT_DOUBLE_EQ(surface.fluid_pressure, 100000.0);
  // 2 m of sea water: 1025 kg/m^3 * 9.80665 m/s^2 * 2 m = 20103.6325 Pa above the surface's.
  EXPECT_NEAR(deep.fluid_pressure, 120103.6325, 1e-6);
}

TEST(RosRunLog, StaticTopicsAreLatchedPerStepOnesAreNot) {
  KeepingSink sink;
  NetSpec net;
  net.polygon_W_m = {{0, 0}, {4, 0}, {4, 3}};
  net.top_depth_m = 0.2;
  net.bottom_depth_m = 2.0;
  McapScene scene;
  scene.frames_X_BF = {{"imu", Pose3::Identity()}};
  scene.net = &net;
  RosRunLog log(scene, RunTopicOptions{}, sink);
  log.write_static(0);
  NavState nav;
  nav.valid = true;
  nav.stamp = 5;
  log.write_estimate(nav);
  EXPECT_TRUE(sink.topics.at("/tf_static").latched);
  EXPECT_TRUE(sink.topics.at("/netpen/markers").latched);
  EXPECT_FALSE(sink.topics.at("/tf").latched);
  EXPECT_FALSE(sink.topics.at("/netpen/estimate").latched);
  EXPECT_EQ(sink.topics.at("/tf").type, "tf2_msgs/msg/TFMessage");
  EXPECT_EQ(decoded<ros2msg::tf2_msgs::TFMessage>(sink.topics.at("/tf").messages.at(0)).transforms.size(), 2u);
}

TEST(RosRunLog, RejectsBadTopicOptions) {
  KeepingSink sink;
  for (auto bad : {RunTopicOptions{-1, 1, 997, 101325}, RunTopicOptions{1, 1, 0, 101325}, RunTopicOptions{1, 1, 997, -1}}) {
    EXPECT_THROW(RosRunLog(McapScene{}, bad, sink), std::invalid_argument);
  }
}

}  // namespace
}  // namespace netpen::rosbridge
