// ros2loc_feed: the camera, IMU and pressure of a known trajectory published over DDS for `netpen
// ros2-localize`, and the node's estimate checked against that trajectory (tests/dds/interop/
// ros2loc_test.sh). TEST ONLY: it renders with the simulator (tests/common/rendered_stream.hpp).
//   ros2loc_feed map FILE           the world's true tag map, for the node's --map
//   ros2loc_feed run SECONDS        publish SECONDS of the stream in real time (Image + CameraInfo at
//                                   10 Hz, Imu at 100 Hz, FluidPressure at 10 Hz), with 3 16UC1 images and
//                                   2 garbage samples on the image topic at 3 s; subscribe to
//                                   /netpen/estimate and /netpen/localizer/pose; check every estimate
//                                   stamped 1 s or more after the start against the truth at its stamp.
// The Cyclone configuration comes from CYCLONEDDS_URI. Exit 0 when the check passes.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "netpen/dds/endpoint.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/ros2msg/messages.hpp"
#include "../../common/rendered_stream.hpp"

namespace {

using namespace netpen;
namespace r2 = ros2msg;
using testing_stream::Kind;

// The node's estimate after its first second, against the truth: 1 cm. The unit test
// (tests/rosbridge/test_ros_localizer.cpp) holds RosLocalizer itself to 5 mm on this stream; over DDS
// messages may arrive out of order or be dropped (keep last 10), which costs the estimate at most a few
// IMU periods of a 5 cm/s motion; 1 cm would still fail on a frame or axis mistake (decimetres).
constexpr double kTolerance_m = 0.01;

int run(double seconds) {
  testing_stream::StreamSpec spec;
  spec.duration_s = seconds;
  const testing_stream::RenderedStream stream(spec);
  dds::Participant p(dds::ParticipantOptions{0, ""});
  dds::Publisher<r2::sensor_msgs::Image> image(p, "/camera/image_raw");
  dds::Publisher<r2::sensor_msgs::CameraInfo> info(p, "/camera/camera_info");
  dds::Publisher<r2::sensor_msgs::Imu> imu(p, "/imu/data");
  dds::Publisher<r2::sensor_msgs::FluidPressure> pressure(p, "/pressure");
  dds::Subscriber<r2::nav_msgs::Odometry> estimate(p, "/netpen/estimate");
  dds::Subscriber<r2::geometry_msgs::PoseWithCovarianceStamped> pose(p, "/netpen/localizer/pose");
  // The node must be there before the stream starts (bounded: 20 s).
  if (!image.raw().wait_for_matched(1, std::chrono::seconds(20)) || !imu.raw().wait_for_matched(1, std::chrono::seconds(5))) {
    std::printf("FAIL: no subscriber to /camera/image_raw and /imu/data after 20 s\n");
    return 1;
  }
  std::vector<r2::nav_msgs::Odometry> odoms;
  std::vector<r2::geometry_msgs::PoseWithCovarianceStamped> poses;
  const auto take = [&] {
    estimate.take(odoms, 1000);
    pose.take(poses, 1000);
  };
  const auto start = std::chrono::steady_clock::now();
  int images = 0;
  bool bad_sent = false;
  for (const auto& e : stream.schedule()) {
    const auto due = start + std::chrono::nanoseconds(e.t - spec.t0);
    std::this_thread::sleep_until(due);
    switch (e.kind) {
      case Kind::kImu: imu.publish(stream.ros_imu(e.t)); break;
      case Kind::kPressure: pressure.publish(stream.ros_pressure(e.t)); break;
      case Kind::kImage:
        info.publish(stream.ros_camera_info(e.t));
        image.publish(stream.ros_image(e.t, e.index));
        ++images;
        break;
    }
    if (!bad_sent && e.t >= spec.t0 + from_seconds(3.0)) {
      bad_sent = true;
      r2::sensor_msgs::Image depth16 = stream.ros_image(e.t, e.index);
      depth16.encoding = "16UC1";
      depth16.step = depth16.width * 2;
      depth16.data.assign(std::size_t{depth16.step} * depth16.height, 0);
      for (int k = 0; k < 3; ++k) image.publish(depth16);
      const std::vector<std::uint8_t> garbage{0x00, 0x01, 0x00, 0x00, 0xff, 0xff, 0xff, 0x7f, 1, 2, 3};
      for (int k = 0; k < 2; ++k) image.raw().write(garbage);
    }
    take();
  }
  // The node releases the last messages after its reorder window; wait for the estimates (bounded).
  for (int k = 0; k < 100; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    take();
  }
  double max_err = 0, sum2 = 0;
  int n = 0;
  for (const auto& o : odoms) {
    const Time t = std::int64_t{o.header.stamp.sec} * 1'000'000'000 + o.header.stamp.nanosec;
    if (o.header.frame_id != "map" || o.child_frame_id != "base_link") {
      std::printf("FAIL: odometry frame %s child %s\n", o.header.frame_id.c_str(), o.child_frame_id.c_str());
      return 1;
    }
    if (t < spec.t0 + from_seconds(1.0)) continue;
    const Eigen::Vector3d truth = stream.p_map_base_enu(t);
    const Eigen::Vector3d est(o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z);
    const double err = (est - truth).norm();
    max_err = std::max(max_err, err);
    sum2 += err * err;
    ++n;
  }
  std::printf("published %d images; received %zu estimates (%d after 1 s), %zu localizer poses, %lld malformed\n", images,
              odoms.size(), n, poses.size(), estimate.stats().malformed);
  if (n == 0) {
    std::printf("FAIL: no estimate after the first second\n");
    return 1;
  }
  std::printf("estimate vs truth after 1 s: RMS %.4f m, max %.4f m (tolerance %.3f m)\n", std::sqrt(sum2 / n), max_err, kTolerance_m);
  // At 100 Hz over (seconds - 1) s, allowing for discovery and the reorder window.
  const int expected = static_cast<int>(100 * (seconds - 1.0));
  if (n < expected * 8 / 10) {
    std::printf("FAIL: %d estimates after 1 s, expected about %d\n", n, expected);
    return 1;
  }
  if (poses.size() < static_cast<std::size_t>(images * 8 / 10)) {
    std::printf("FAIL: %zu localizer poses for %d images\n", poses.size(), images);
    return 1;
  }
  if (max_err > kTolerance_m) {
    std::printf("FAIL: estimate off the truth by %.4f m\n", max_err);
    return 1;
  }
  std::printf("ok\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc >= 3 ? argv[1] : "";
    if (mode == "map") {
      const netpen::testing_stream::RenderedStream stream;
      netpen::mapping::save_tag_map(stream.true_map(), argv[2]);
      return 0;
    }
    if (mode == "run") return run(std::atof(argv[2]));
    std::fprintf(stderr, "usage: ros2loc_feed map FILE | run SECONDS\n");
    return 2;
  } catch (const std::exception& e) {
    std::printf("FAIL: %s\n", e.what());
    return 1;
  }
}
