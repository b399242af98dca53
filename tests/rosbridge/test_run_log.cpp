// McapRunLog: a short synthetic run written and read back with netpen's reader: topics, counts at
// the configured rates, decoded values equal to the conversions', a clean summary, and no file at
// the final path when the log is never closed.
#include <unistd.h>

#include <filesystem>
#include <map>

#include <gtest/gtest.h>

#include "netpen/mcap/reader.hpp"
#include "netpen/rosbridge/run_log.hpp"

namespace netpen::rosbridge {
namespace {

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("netpen-rosbridge-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

McapScene scene(const NetSpec& net, const mapping::TagMap& map) {
  McapScene s;
  s.frames_X_BF = {{"camera0", make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.2, 0, 0.1))},
                   {"imu", Pose3::Identity()}};
  s.net = &net;
  s.map = &map;
  vision::CameraIntrinsics in;
  in.width_px = 40;  // vision::kMinImageSidePx is 32
  in.height_px = 32;
  in.fx = in.fy = 50;
  in.cx = 20;
  in.cy = 16;
  s.cameras.emplace_back(in);
  return s;
}

NavState nav_at(Time t) {
  NavState s;
  s.valid = true;
  s.stamp = t;
  s.p_WB_m = {0.1 * to_seconds(t), 2.0, 1.5};
  s.q_WB = Eigen::AngleAxisd(0.2 * to_seconds(t), Eigen::Vector3d::UnitZ());
  s.v_B_m_s = {0.1, 0, 0};
  s.w_B_rad_s = {0, 0, 0.2};
  s.covariance = Eigen::Matrix<double, 12, 12>::Identity() * 0.01;
  return s;
}

TEST(McapRunLog, WritesTopicsAtTheirRates) {
  const auto dir = fresh_dir("rates");
  NetSpec net;
  net.polygon_W_m = {{0, 0}, {4, 0}, {4, 3}, {0, 3}};
  net.top_depth_m = 0.2;
  net.bottom_depth_m = 2.0;
  mapping::TagMap map;
  map.bodies.emplace_back();
  map.bodies[0].tags.push_back({7, 0.1, make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 0, 1))});
  McapLogOptions opt;
  opt.image_hz = 2.0;
  opt.diagnostics_hz = 1.0;
  {
    McapRunLog log(dir / "run.mcap", scene(net, map), opt);
    log.write_static(0);
    ImageFrame im;
    im.image.width = 40;
    im.image.height = 32;
    im.image.pixels.assign(40 * 32, 100);
    for (Time t = 0; t < from_seconds(2.0); t += 1'000'000) {  // a 1 kHz loop for 2 s
      if (t % 50'000'000 == 0) {  // 20 Hz camera
        im.capture_stamp = t;
        log.write_image(im);
      }
      if (t % 20'000'000 == 0) {  // 50 Hz control
        log.write_estimate(nav_at(t));
        log.write_control(t, Wrench4(1, 2, 3, 4), ThrusterCommands{0.1, 0.2, 0.3, 0.4, 0.5, 0.6});
        log.write_mission_state(t, t < from_seconds(1.0) ? "Descend" : "FollowNet");
        log.write_diagnostics(t, nullptr);
      }
    }
    log.close();
  }
  mcap::McapReader r = mcap::McapReader::open(dir / "run.mcap");
  EXPECT_TRUE(r.check_summary().empty());
  std::map<std::string, int> count;
  int estimates_checked = 0;
  r.read_messages([&](const mcap::MessageView& m) {
    ++count[m.channel->topic];
    if (m.channel->topic == "/netpen/estimate") {
      rm::nav_msgs::Odometry got, want;
      ASSERT_TRUE(rm::decode(m.data, got));
      fill_odometry(nav_at(static_cast<Time>(m.log_time)), want);
      EXPECT_EQ(got.pose.pose.position.x, want.pose.pose.position.x);
      EXPECT_EQ(got.pose.pose.orientation.z, want.pose.pose.orientation.z);
      EXPECT_EQ(got.pose.covariance, want.pose.covariance);
      EXPECT_EQ(got.twist.twist.angular.z, want.twist.twist.angular.z);
      ++estimates_checked;
    }
    if (m.channel->topic == "/tf") {
      rm::tf2_msgs::TFMessage tf;
      ASSERT_TRUE(rm::decode(m.data, tf));
      ASSERT_EQ(tf.transforms.size(), 2u);
      EXPECT_EQ(tf.transforms[0].header.frame_id, "map");
      EXPECT_EQ(tf.transforms[0].child_frame_id, "odom");
      EXPECT_EQ(tf.transforms[1].child_frame_id, "base_link");
    }
    if (m.channel->topic == "/tf_static") {
      rm::tf2_msgs::TFMessage tf;
      ASSERT_TRUE(rm::decode(m.data, tf));
      ASSERT_EQ(tf.transforms.size(), 2u);
      EXPECT_EQ(tf.transforms[0].child_frame_id, "camera0");
      EXPECT_DOUBLE_EQ(tf.transforms[0].transform.translation.z, -0.1);  // 0.1 m below the FRD origin
    }
    if (m.channel->topic == "/netpen/markers") {
      rm::visualization_msgs::MarkerArray ma;
      ASSERT_TRUE(rm::decode(m.data, ma));
      ASSERT_EQ(ma.markers.size(), 4u);  // net lines, net panels, tag 7 plate and its id
      // Per vertex of the 4-vertex net: top and bottom edges and a post (6 line points), two triangles.
      EXPECT_EQ(ma.markers[0].type, rm::visualization_msgs::Marker::kLineList);
      EXPECT_EQ(ma.markers[0].points.size(), 4u * 6u);
      EXPECT_EQ(ma.markers[1].type, rm::visualization_msgs::Marker::kTriangleList);
      EXPECT_EQ(ma.markers[1].points.size(), 4u * 6u);
      EXPECT_EQ(ma.markers[2].ns, "tags");
      EXPECT_EQ(ma.markers[3].text, "7");
    }
  });
  EXPECT_EQ(estimates_checked, 100);
  EXPECT_EQ(count["/netpen/estimate"], 100);
  EXPECT_EQ(count["/tf"], 100);
  EXPECT_EQ(count["/netpen/wrench"], 100);
  EXPECT_EQ(count["/netpen/thrusters"], 100);
  EXPECT_EQ(count["/netpen/mission/state"], 2);
  EXPECT_EQ(count["/camera/image_raw"], 4);  // 2 Hz over 2 s
  EXPECT_EQ(count["/camera/camera_info"], 4);
  EXPECT_EQ(count["/diagnostics"], 2);
  EXPECT_EQ(count["/tf_static"], 1);
  EXPECT_EQ(count["/netpen/markers"], 1);
  std::filesystem::remove_all(dir);
}

TEST(McapRunLog, ImageRateZeroWritesNoImages) {
  const auto dir = fresh_dir("noimg");
  McapLogOptions opt;
  opt.image_hz = 0;
  {
    McapRunLog log(dir / "run.mcap", McapScene{}, opt);
    ImageFrame im;
    im.image.width = 2;
    im.image.height = 1;
    im.image.pixels = {1, 2};
    for (int i = 0; i < 10; ++i) {
      im.capture_stamp = i * 100'000'000;
      log.write_image(im);
    }
    log.close();
  }
  mcap::McapReader r = mcap::McapReader::open(dir / "run.mcap");
  ASSERT_TRUE(r.statistics());
  EXPECT_EQ(r.statistics()->message_count, 0u);
  std::filesystem::remove_all(dir);
}

// run.mcap is written in place (a killed run keeps what it flushed): an unclosed log is a file without
// summary or footer, refused by the strict reader and read by the lenient one.
TEST(McapRunLog, UnclosedLogIsReadLenientlyAndRefusedStrictly) {
  const auto dir = fresh_dir("unclosed");
  {
    McapRunLog log(dir / "run.mcap", McapScene{}, McapLogOptions{});
    log.write_estimate(nav_at(0));
  }
  ASSERT_TRUE(std::filesystem::exists(dir / "run.mcap"));
  EXPECT_THROW(mcap::McapReader::open(dir / "run.mcap"), mcap::McapError);
  mcap::ReadOptions lenient;
  lenient.strict = false;
  EXPECT_NO_THROW(mcap::McapReader::open(dir / "run.mcap", lenient));
  std::filesystem::remove_all(dir);
}

TEST(McapRunLog, RejectsBadOptions) {
  McapLogOptions o;
  o.image_hz = -1;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o = {};
  o.zstd_level = 20;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o = {};
  o.diagnostics_hz = std::nan("");
  EXPECT_THROW(validate(o), std::invalid_argument);
}

}  // namespace
}  // namespace netpen::rosbridge
