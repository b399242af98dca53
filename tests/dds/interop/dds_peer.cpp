// dds_peer: netpen's side of the DDS interop tests, on netpen's dds module and ros2msg encoder.
//   dds_peer publish DOMAIN SECONDS   publishes known messages at 10 Hz (the values wire_test.sh expects):
//                                     /netpen/estimate, /netpen/localizer/pose, /tf, /tf_static (latched)
//                                     and /camera/image_raw (64x48 mono8, pixel (7x + 13y) mod 256)
//   dds_peer garbage DOMAIN SECONDS   a raw peer: on /netpen/estimate, truncated and garbage payloads
//                                     interleaved with good Odometry, at 20 Hz
//   dds_peer listen DOMAIN SECONDS N  netpen's Subscriber<Odometry> on /netpen/estimate: takes until N good
//                                     messages and at least one malformed one arrived, prints its counts;
//                                     exit 0 then, 1 at the timeout
// The Cyclone configuration comes from CYCLONEDDS_URI (the tests set the loopback file).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "netpen/dds/endpoint.hpp"
#include "netpen/ros2msg/messages.hpp"

namespace {

using namespace netpen;
using namespace std::chrono_literals;
namespace rm = ros2msg;

rm::builtin_interfaces::Time stamp() { return rm::builtin_interfaces::Time::from_ns(12'345'678'901); }

rm::nav_msgs::Odometry odometry() {
  rm::nav_msgs::Odometry m;
  m.header.stamp = stamp();
  m.header.frame_id = "map";
  m.child_frame_id = "base_link";
  m.pose.pose.position = {1.5, -2.25, -3.0};
  m.pose.pose.orientation = {0.0, 0.0, 0.38268343236508984, 0.9238795325112867};  // 45 deg about z
  for (std::size_t i = 0; i < 36; ++i) m.pose.covariance[i] = 0.001 * static_cast<double>(i);
  m.twist.twist.linear = {0.25, 0.0, 0.0};
  return m;
}

rm::geometry_msgs::TransformStamped transform(const char* parent, const char* child, double x, double y, double z) {
  rm::geometry_msgs::TransformStamped t;
  t.header.stamp = stamp();
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation = {x, y, z};
  t.transform.rotation = {0, 0, 0, 1};
  return t;
}

using Clock = std::chrono::steady_clock;
Clock::time_point after(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}
bool until(Clock::time_point end) { return Clock::now() < end; }

int publish(dds::Participant& pp, double seconds) {
  dds::Publisher<rm::nav_msgs::Odometry> odom(pp, "/netpen/estimate");
  dds::Publisher<rm::geometry_msgs::PoseWithCovarianceStamped> pose(pp, "/netpen/localizer/pose");
  dds::Publisher<rm::tf2_msgs::TFMessage> tf(pp, "/tf");
  dds::Publisher<rm::tf2_msgs::TFMessage> tf_static(pp, "/tf_static", dds::ros_latched_qos());
  dds::Publisher<rm::sensor_msgs::Image> image(pp, "/camera/image_raw");

  rm::tf2_msgs::TFMessage st;
  st.transforms = {transform("base_link", "camera0", 0.05, 0, 0), transform("base_link", "imu", 0, 0, 0)};
  tf_static.publish(st);
  rm::tf2_msgs::TFMessage dyn;
  dyn.transforms = {transform("map", "odom", 0.1, 0.2, 0.3), transform("odom", "base_link", 1.4, -2.45, -3.3)};
  rm::geometry_msgs::PoseWithCovarianceStamped p;
  p.header = odometry().header;
  p.pose = odometry().pose;
  p.pose.covariance[0] = 0.0004;
  rm::sensor_msgs::Image im;
  im.header.stamp = stamp();
  im.header.frame_id = "camera0";
  im.width = 64;
  im.height = 48;
  im.encoding = "mono8";
  im.step = 64;
  for (std::uint32_t y = 0; y < im.height; ++y) {
    for (std::uint32_t x = 0; x < im.width; ++x) im.data.push_back(static_cast<std::uint8_t>((7 * x + 13 * y) % 256));
  }
  const auto end = after(seconds);
  while (until(end)) {
    odom.publish(odometry());
    pose.publish(p);
    tf.publish(dyn);
    image.publish(im);
    std::this_thread::sleep_for(100ms);
  }
  return 0;
}

int garbage(dds::Participant& pp, double seconds) {
  dds::RawWriter raw(pp, "/netpen/estimate", "nav_msgs/msg/Odometry", dds::ros_default_qos());
  std::vector<std::uint8_t> good;
  rm::encode(odometry(), good);
  const std::vector<std::uint8_t> truncated(good.begin(), good.begin() + static_cast<long>(good.size() / 3));
  std::vector<std::uint8_t> huge_string = good;  // frame_id's length says 2 GB
  huge_string[4 + 8 + 3] = 0x7f;
  const std::vector<std::uint8_t> junk = {0xff, 0x13, 0x00, 0x00, 0xde, 0xad, 0xbe, 0xef};
  const auto end = after(seconds);
  while (until(end)) {
    raw.write(truncated);
    raw.write(huge_string);
    raw.write(junk);
    raw.write(good);
    std::this_thread::sleep_for(50ms);
  }
  return 0;
}

int listen(dds::Participant& pp, double seconds, long long n) {
  dds::Subscriber<rm::nav_msgs::Odometry> sub(pp, "/netpen/estimate");
  std::vector<rm::nav_msgs::Odometry> got;
  const auto end = after(seconds);
  while (until(end) && (static_cast<long long>(got.size()) < n || sub.stats().malformed == 0)) {
    if (sub.wait(100ms)) sub.take(got, 64);
  }
  const bool frames_ok = !got.empty() && got.back().header.frame_id == "map" && got.back().child_frame_id == "base_link";
  std::printf("listen received=%lld malformed=%lld good=%zu frames_ok=%d last_error=%s\n", sub.stats().received,
              sub.stats().malformed, got.size(), frames_ok ? 1 : 0, sub.stats().last_error.c_str());
  return static_cast<long long>(got.size()) >= n && sub.stats().malformed > 0 && frames_ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: dds_peer publish|garbage DOMAIN SECONDS | listen DOMAIN SECONDS N\n");
    return 2;
  }
  try {
    const std::string mode = argv[1];
    netpen::dds::Participant pp(netpen::dds::ParticipantOptions{static_cast<std::uint32_t>(std::atoi(argv[2])), ""});
    const double seconds = std::atof(argv[3]);
    if (mode == "publish") return publish(pp, seconds);
    if (mode == "garbage") return garbage(pp, seconds);
    if (mode == "listen" && argc >= 5) return listen(pp, seconds, std::atoll(argv[4]));
    std::fprintf(stderr, "dds_peer: unknown mode %s\n", mode.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_peer: %s\n", e.what());
    return 2;
  }
}
