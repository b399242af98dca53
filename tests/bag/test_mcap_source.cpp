// The ROS 2 side of the bag module: BagSource over rosbag2's real MCAP file, over MCAP bags netpen's
// own writer makes (image, calibration, IMU, pressure, AprilTag detections), and over damaged ones;
// and `netpen bag-info` / `netpen detect BAG --topic` end to end.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../common/cli_run.hpp"
#include "../vision/synthetic_tag.hpp"
#include "bag_test_util.hpp"
#include "netpen/bag/bag_source.hpp"
#include "netpen/bag/typed_decode.hpp"
#include "netpen/mcap/writer.hpp"
#include "netpen/ros2msg/messages.hpp"

namespace netpen::bag {
namespace {

using namespace testing;
namespace r2 = ros2msg;

TEST(Ros2Bag, RealRosbag2FileListsAsItsMetadataSays) {
  const fs::path mcap = ros2bags_dir() / "test_bag_mcap.mcap";
  if (!fs::exists(mcap)) GTEST_SKIP() << mcap << " is absent";
  const YAML::Node meta = YAML::LoadFile((ros2bags_dir() / "test_bag_mcap.metadata.yaml").string())["rosbag2_bagfile_information"];
  std::map<std::string, std::pair<std::string, std::uint64_t>> want;
  for (const auto& t : meta["topics_with_message_count"])
    want[t["topic_metadata"]["name"].as<std::string>()] = {t["topic_metadata"]["type"].as<std::string>(), t["message_count"].as<std::uint64_t>()};
  const auto b = open_bag(mcap);
  EXPECT_TRUE(b->problems().empty());
  std::map<std::string, std::pair<std::string, std::uint64_t>> got;
  std::uint64_t total = 0;
  Time first = 0, last = 0;
  for (const auto& t : b->topics()) {
    got[t.topic] = {t.type, t.count};
    if (t.count) first = total ? std::min(first, t.first_ns) : t.first_ns, last = std::max(last, t.last_ns), total += t.count;
  }
  EXPECT_EQ(got, want);
  EXPECT_EQ(total, meta["message_count"].as<std::uint64_t>());
  EXPECT_EQ(first, meta["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>());
  EXPECT_EQ(last - first, meta["duration"]["nanoseconds"].as<std::int64_t>());
  // The sensor types netpen decodes, decoded from rosbag2's own bytes. Its Image is a stub (480 rows of
  // 1920 bytes declared, 30 bytes of data): typed decoding refuses it, with the reason.
  std::map<MessageKind, int> decoded;
  std::vector<std::string> topics;
  for (const auto& t : b->topics())
    if (kind_of(t) != MessageKind::kUnknown) topics.push_back(t.topic);
  EXPECT_EQ(topics.size(), 6u);  // Image, CompressedImage, CameraInfo, Imu, FluidPressure, Odometry
  b->read(topics, [&](const BagMessage& m) {
    std::string error;
    bool ok = false;
    switch (kind_of(*m.topic)) {
      case MessageKind::kImage:
      case MessageKind::kCompressedImage: {
        BagImage im;
        ok = decode_image(m, im, error);
        break;
      }
      case MessageKind::kCameraInfo: {
        BagCameraInfo c;
        ok = decode_camera_info(m, c, error);
        break;
      }
      case MessageKind::kImu: {
        ImuSample s;
        ok = decode_imu(m, s, error);
        break;
      }
      case MessageKind::kFluidPressure: {
        DepthSample s;
        ok = decode_depth(m, PressureToDepth{}, s, error);
        break;
      }
      case MessageKind::kOdometry: {
        BagOdometry o;
        ok = decode_odometry(m, o, error);
        if (ok) {
          EXPECT_EQ(o.frame_id, "test_frame");
          EXPECT_EQ(o.child_frame_id, "base_link");
          EXPECT_NEAR(o.q_frame_child.norm(), 1.0, 1e-12);
        }
        break;
      }
      default: break;
    }
    if (kind_of(*m.topic) == MessageKind::kImage) {
      EXPECT_FALSE(ok);
      EXPECT_NE(error.find("image of 480 rows of 1920 bytes holds only 30 bytes"), std::string::npos) << error;
      return;
    }
    EXPECT_TRUE(ok) << m.topic->topic << ": " << error;
    if (ok) ++decoded[kind_of(*m.topic)];
  });
  EXPECT_EQ(decoded.size(), 5u);
  for (const auto& [k, n] : decoded) EXPECT_EQ(n, 2) << to_string(k);
}

// A small ROS 2 bag written with netpen's MCAP writer.
struct Ros2BagWriter {
  explicit Ros2BagWriter(const fs::path& p, mcap::Compression c = mcap::Compression::kZstd) : w(p, options(c)) {}
  static mcap::WriterOptions options(mcap::Compression c) {
    mcap::WriterOptions o;
    o.compression = c;
    o.chunk_size_bytes = 4096;
    return o;
  }
  template <class T>
  std::uint16_t channel(const std::string& topic) {
    return w.add_channel(w.add_schema(T::kTypeName, "ros2msg", r2::schema_text<T>()), topic, "cdr");
  }
  template <class T>
  void write(std::uint16_t ch, Time t, const T& msg) {
    r2::encode(msg, buf);
    w.write(ch, static_cast<std::uint64_t>(t), static_cast<std::uint64_t>(t), buf);
  }
  mcap::McapWriter w;
  std::vector<std::uint8_t> buf;
};

r2::std_msgs::Header header(Time t, const std::string& frame) {
  r2::std_msgs::Header h;
  h.stamp = r2::builtin_interfaces::Time::from_ns(t);
  h.frame_id = frame;
  return h;
}

TEST(Ros2Bag, NetpensOwnBagOfEveryDecodedTypeReadsBack) {
  const fs::path dir = temp_dir("ros2");
  const fs::path p = dir / "sensors.mcap";
  {
    Ros2BagWriter w(p);
    const auto imu = w.channel<r2::sensor_msgs::Imu>("/imu");
    const auto pressure = w.channel<r2::sensor_msgs::FluidPressure>("/pressure");
    const auto tags = w.channel<r2::apriltag_msgs::AprilTagDetectionArray>("/tags");
    for (int k = 0; k < 50; ++k) {
      const Time t = 1'000'000'000 + 20'000'000LL * k;
      r2::sensor_msgs::Imu m;
      m.header = header(t - 1000, "imu");
      m.angular_velocity.x = 0.01 * k;
      m.linear_acceleration.z = -9.81;
      w.write(imu, t, m);
      r2::sensor_msgs::FluidPressure fp;
      fp.header = header(t, "depth");
      fp.fluid_pressure = 101325.0 + 1025.0 * 9.80665 * 0.1 * k;  // 0.1 k metres down
      w.write(pressure, t + 5, fp);
      if (k % 10 == 0) {
        r2::apriltag_msgs::AprilTagDetectionArray a;
        a.header = header(t, "cam");
        a.detections.resize(1);
        a.detections[0].id = k;
        a.detections[0].decision_margin = 42.5f;
        for (int c = 0; c < 4; ++c) a.detections[0].corners[static_cast<std::size_t>(c)] = {10.0 * c, 100.0 + c};
        w.write(tags, t + 7, a);
      }
    }
    w.w.close();
  }
  const auto b = open_bag(p);
  ASSERT_EQ(b->topics().size(), 3u);
  EXPECT_EQ(b->topic("/imu").count, 50u);
  EXPECT_EQ(kind_of(b->topic("/tags")), MessageKind::kTagDetections);
  std::vector<Time> times;
  int imus = 0, depths = 0, frames = 0;
  b->read({"/imu", "/pressure", "/tags"}, [&](const BagMessage& m) {
    times.push_back(m.log_time_ns);
    std::string error;
    if (m.topic->topic == "/imu") {
      ImuSample s;
      ASSERT_TRUE(decode_imu(m, s, error)) << error;
      EXPECT_EQ(s.stamp, m.log_time_ns - 1000);
      EXPECT_DOUBLE_EQ(s.gyro_rad_s.x(), 0.01 * imus++);
      EXPECT_EQ(s.accel_m_s2.z(), -9.81);
    } else if (m.topic->topic == "/pressure") {
      DepthSample d;
      ASSERT_TRUE(decode_depth(m, PressureToDepth{}, d, error)) << error;
      EXPECT_NEAR(d.depth_m, 0.1 * depths++, 1e-12);
    } else {
      DetectionFrame f;
      ASSERT_TRUE(decode_detections(m, f, error)) << error;
      ASSERT_EQ(f.tags.size(), 1u);
      EXPECT_EQ(f.tags[0].id, 10 * frames++);
      EXPECT_EQ(f.tags[0].decision_margin, 42.5);
      for (int c = 0; c < 4; ++c) EXPECT_EQ(f.tags[0].corners_px[static_cast<std::size_t>(c)], Eigen::Vector2d(10.0 * (3 - c), 103.0 - c));
      EXPECT_EQ(f.delivery_stamp, m.log_time_ns);
    }
  });
  EXPECT_EQ(imus, 50);
  EXPECT_EQ(depths, 50);
  EXPECT_EQ(frames, 5);
  EXPECT_TRUE(std::is_sorted(times.begin(), times.end()));
  fs::remove_all(dir);
}

TEST(Ros2Bag, DamagedAndForeignMcapFilesGiveClearErrors) {
  const fs::path dir = temp_dir("ros2bad");
  const fs::path p = dir / "imu.mcap";
  {
    Ros2BagWriter w(p, mcap::Compression::kNone);
    const auto imu = w.channel<r2::sensor_msgs::Imu>("/imu");
    const auto other = w.w.add_channel(w.w.add_schema("pkg.Thing", "protobuf", "\x0a\x03"), "/thing", "protobuf");
    for (int k = 0; k < 400; ++k) {
      r2::sensor_msgs::Imu m;
      m.header = header(k, "imu");
      w.write(imu, k, m);
    }
    const std::vector<std::uint8_t> pb = {8, 1};
    w.w.write(other, 5, 5, pb);
    w.w.close();
  }
  const std::vector<std::uint8_t> bytes = read_bytes(p);
  {  // Unknown schema encoding: listed, never decoded as a ROS type.
    const auto b = open_bag(p);
    EXPECT_TRUE(b->problems().empty());
    EXPECT_EQ(kind_of(b->topic("/thing")), MessageKind::kUnknown);
    EXPECT_EQ(b->topic("/thing").encoding_name, "protobuf / protobuf");
    b->read({"/thing"}, [](const BagMessage& m) {
      ImuSample s;
      std::string error;
      EXPECT_FALSE(decode_imu(m, s, error));
      EXPECT_NE(error.find("encoding protobuf / protobuf is not ROS 1 or ROS 2"), std::string::npos) << error;
    });
  }
  {  // Truncated: what comes before the cut is read, and the problem says where.
    std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(bytes.size() / 2));
    write_bytes(dir / "truncated.mcap", cut);
    const auto b = open_bag(dir / "truncated.mcap");
    ASSERT_FALSE(b->problems().empty());
    EXPECT_NE(b->problems()[0].find("truncated.mcap: offset "), std::string::npos) << b->problems()[0];
    int n = 0;
    b->read({"/imu"}, [&](const BagMessage&) { ++n; });
    EXPECT_GT(n, 50);
    EXPECT_LT(n, 400);
  }
  {  // A flipped byte inside a chunk: its CRC disagrees; that chunk is skipped, the others read.
    std::vector<std::uint8_t> bad = bytes;
    bad[bytes.size() / 3] ^= 0x01;
    write_bytes(dir / "crc.mcap", bad);
    const auto b = open_bag(dir / "crc.mcap");
    int n = 0;
    b->read({"/imu"}, [&](const BagMessage&) { ++n; });
    const auto problems = b->problems();
    ASSERT_FALSE(problems.empty());
    bool crc = false;
    for (const auto& s : problems) crc = crc || s.find("CRC") != std::string::npos;
    EXPECT_TRUE(crc) << problems[0];
    EXPECT_GT(n, 200);
    EXPECT_LT(n, 400);
  }
  fs::remove_all(dir);
}

// ---- end to end: netpen detect on an MCAP bag of a rendered tag -----------------------------------------

TEST(DetectFromBag, FindsTheTagInImageTopicsOfEveryEncoding) {
  const fs::path dir = temp_dir("detect");
  vision::CameraIntrinsics in;
  in.width_px = 640, in.height_px = 480, in.fx = 500, in.fy = 500, in.cx = 319.5, in.cy = 239.5;
  const vision::CameraModel cam(in);
  const vision::testing::SceneTag tag{7, 0.16, vision::testing::facing_pose(0.02, -0.01, 1.0, 10, 20)};
  const cv::Mat grey = vision::testing::render_tags(cam, {tag});
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  std::vector<std::uint8_t> png;
  cv::imencode(".png", grey, png);
  const fs::path p = dir / "camera.mcap";
  {
    Ros2BagWriter w(p);
    const auto mono = w.channel<r2::sensor_msgs::Image>("/camera/image_raw");
    const auto colour = w.channel<r2::sensor_msgs::Image>("/camera/image_bgr");
    const auto depth16 = w.channel<r2::sensor_msgs::Image>("/camera/depth");
    const auto compressed = w.channel<r2::sensor_msgs::CompressedImage>("/camera/image_raw/compressed");
    const auto info = w.channel<r2::sensor_msgs::CameraInfo>("/camera/camera_info");
    const auto imu = w.channel<r2::sensor_msgs::Imu>("/imu");
    for (int k = 0; k < 3; ++k) {
      const Time t = 1'700'000'000'000'000'000LL + 100'000'000LL * k;
      r2::sensor_msgs::Image im;
      im.header = header(t, "camera");
      im.height = 480, im.width = 640, im.encoding = "mono8", im.step = 640;
      im.data.assign(grey.data, grey.data + grey.total());
      w.write(mono, t, im);
      im.encoding = "bgr8", im.step = 640 * 3;
      im.data.assign(bgr.data, bgr.data + bgr.total() * 3);
      w.write(colour, t, im);
      im.encoding = "16UC1", im.step = 640 * 2;
      im.data.assign(640 * 480 * 2, 0);
      w.write(depth16, t, im);
      r2::sensor_msgs::CompressedImage c;
      c.header = header(t, "camera");
      c.format = "png";
      c.data = png;
      w.write(compressed, t, c);
      r2::sensor_msgs::CameraInfo ci;
      ci.header = header(t, "camera");
      ci.width = 640, ci.height = 480, ci.distortion_model = "plumb_bob", ci.d = {0, 0, 0, 0, 0};
      ci.k = {500, 0, 319.5, 0, 500, 239.5, 0, 0, 1};
      w.write(info, t, ci);
      r2::sensor_msgs::Imu m;
      m.header = header(t, "imu");
      w.write(imu, t, m);
    }
    w.w.close();
  }
  using testing_cli::run_netpen;
  const auto info = run_netpen("bag-info " + p.string());
  EXPECT_EQ(info.status, 0) << info.out;
  EXPECT_NE(info.out.find("/camera/image_raw/compressed"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("compressed image"), std::string::npos) << info.out;
  for (const std::string topic : {"/camera/image_raw", "/camera/image_bgr", "/camera/image_raw/compressed"}) {
    const auto r = run_netpen("detect " + p.string() + " --topic " + topic +
                              " --camera-info-topic /camera/camera_info --tag-size 0.16 --json");
    ASSERT_EQ(r.status, 0) << topic << ": " << r.out;
    for (const char* s : {"\"frames\":3,", "\"frames_with_detections\":3", "\"detections\":3,"})
      EXPECT_NE(r.out.find(s), std::string::npos) << s << " in " << r.out;
    EXPECT_NE(r.out.find("\"id\":7"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\"poses_accepted\":3"), std::string::npos) << r.out;
  }
  const auto bad = run_netpen("detect " + p.string() + " --topic /camera/depth");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("image encoding '16UC1' is not read"), std::string::npos) << bad.out;
  const auto imu = run_netpen("detect " + p.string() + " --topic /imu");
  EXPECT_NE(imu.status, 0);
  EXPECT_NE(imu.out.find("topic /imu is sensor_msgs/msg/Imu"), std::string::npos) << imu.out;
  const auto missing = run_netpen("detect " + p.string() + " --topic /cam0/image");
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.out.find("topic /cam0/image is not in the bag; it holds: /camera/camera_info"), std::string::npos)
      << missing.out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace netpen::bag
