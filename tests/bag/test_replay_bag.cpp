// netpen replay --bag end to end: a ROS 2 MCAP bag written with netpen's own MCAP writer, and the same
// messages as a ROS 1 bag written by python3-rosbag (tests/bag/to_ros1_bag.py; skipped without it), of
// a known trajectory (tests/common/rendered_stream.hpp: the simulator renders the camera; test code
// only). Each message is logged 30 ms (images) or 2 ms after its stamp, as a recorder receives them, so
// log-time order is not stamp order. The replay's estimate.tum is checked against the truth; the other
// outputs (onboard.csv, summary.json, run.mcap) against each other.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "../common/cli_run.hpp"
#include "../common/rendered_stream.hpp"
#include "bag_test_util.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/mcap/reader.hpp"
#include "netpen/mcap/writer.hpp"
#include "netpen/ros2msg/cdr.hpp"
#include "netpen/ros2msg/schema.hpp"

namespace netpen::bag {
namespace {

namespace fs = std::filesystem;
namespace r2 = ros2msg;
using testing::temp_dir;
using testing_stream::Kind;

constexpr Time kImageLatency = 30'000'000, kSensorLatency = 2'000'000;
// As tests/rosbridge/test_ros_localizer.cpp (the same RosLocalizer on the same stream): 5 mm.
constexpr double kTolerance_m = 0.005;

struct Writer {
  explicit Writer(const fs::path& p) : w(p, mcap::WriterOptions{}) {}
  template <class T>
  std::uint16_t channel(const std::string& topic) {
    return w.add_channel(w.add_schema(T::kTypeName, "ros2msg", r2::schema_text<T>()), topic, "cdr");
  }
  template <class T>
  void write(std::uint16_t ch, Time log, const T& msg) {
    r2::encode(msg, buf);
    w.write(ch, static_cast<std::uint64_t>(log), static_cast<std::uint64_t>(log), buf);
  }
  mcap::McapWriter w;
  std::vector<std::uint8_t> buf;
};

// The MCAP bag, and the same messages listed for to_ros1_bag.py.
void write_bags(const testing_stream::RenderedStream& s, const fs::path& mcap_path, const fs::path& dump) {
  struct Entry {
    Time log;
    int order;
    std::function<void()> write;
  };
  Writer w(mcap_path);
  const auto image = w.channel<r2::sensor_msgs::Image>("/camera/image_raw");
  const auto info = w.channel<r2::sensor_msgs::CameraInfo>("/camera/camera_info");
  const auto imu = w.channel<r2::sensor_msgs::Imu>("/imu/data");
  const auto pressure = w.channel<r2::sensor_msgs::FluidPressure>("/pressure");
  fs::create_directories(dump);
  std::ofstream list(dump / "messages.txt");
  char line[1024];
  std::vector<Entry> entries;
  int order = 0;
  for (const auto& e : s.schedule()) {
    switch (e.kind) {
      case Kind::kImu:
        entries.push_back({e.t + kSensorLatency, order++, [&, t = e.t] {
                             const auto m = s.ros_imu(t);
                             w.write(imu, t + kSensorLatency, m);
                             std::snprintf(line, sizeof line, "imu %lld %lld %.17g %.17g %.17g %.17g %.17g %.17g\n",
                                           static_cast<long long>(t + kSensorLatency), static_cast<long long>(t),
                                           m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z,
                                           m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z);
                             list << line;
                           }});
        break;
      case Kind::kPressure:
        entries.push_back({e.t + kSensorLatency, order++, [&, t = e.t] {
                             const auto m = s.ros_pressure(t);
                             w.write(pressure, t + kSensorLatency, m);
                             std::snprintf(line, sizeof line, "pressure %lld %lld %.17g\n", static_cast<long long>(t + kSensorLatency),
                                           static_cast<long long>(t), m.fluid_pressure);
                             list << line;
                           }});
        break;
      case Kind::kImage:
        entries.push_back({e.t + kImageLatency, order++, [&, t = e.t, i = e.index] {
                             const auto c = s.ros_camera_info(t);
                             w.write(info, t + kImageLatency, c);
                             std::ostringstream ci;
                             ci.precision(17);
                             ci << "info " << t + kImageLatency << " " << t << " " << c.width << " " << c.height << " "
                                << c.distortion_model;
                             for (double k : c.k) ci << " " << k;
                             for (double d : c.d) ci << " " << d;
                             list << ci.str() << "\n";
                             const auto m = s.ros_image(t, i);
                             w.write(image, t + kImageLatency, m);
                             const std::string file = "image" + std::to_string(i) + ".raw";
                             std::ofstream(dump / file, std::ios::binary)
                                 .write(reinterpret_cast<const char*>(m.data.data()), static_cast<std::streamsize>(m.data.size()));
                             list << "image " << t + kImageLatency << " " << t << " " << m.width << " " << m.height << " " << file << "\n";
                           }});
        break;
    }
  }
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.log < b.log; });
  for (const auto& e : entries) e.write();
  w.w.close();
}

// estimate.tum rows after the first second against the truth (ENU); returns the rows checked.
int check_estimate(const testing_stream::RenderedStream& s, const fs::path& tum, double* max_err) {
  std::ifstream in(tum);
  std::string line;
  int n = 0;
  *max_err = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    double t, x, y, z;
    is >> t >> x >> y >> z;
    const Time ns = static_cast<Time>(std::llround(t * 1e9));
    if (ns < s.spec().t0 + from_seconds(1.0)) continue;
    *max_err = std::max(*max_err, (Eigen::Vector3d(x, y, z) - s.p_map_base_enu(ns)).norm());
    ++n;
  }
  return n;
}

class ReplayBag : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    testing_stream::StreamSpec spec;
    spec.duration_s = 5.0;
    stream_ = new testing_stream::RenderedStream(spec);
    dir_ = new fs::path(temp_dir("replay"));
    write_bags(*stream_, *dir_ / "stream.mcap", *dir_ / "dump");
    mapping::save_tag_map(stream_->true_map(), *dir_ / "map.yaml");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete stream_;
    delete dir_;
  }
  static testing_cli::CliRun replay(const fs::path& bag, const fs::path& out, const std::string& extra = "") {
    return testing_cli::run_netpen("replay --bag " + bag.string() +
                                   " --image-topic /camera/image_raw --camera-info-topic /camera/camera_info --imu-topic "
                                   "/imu/data --pressure-topic /pressure --water-density 997 --profile tank --map " +
                                   (*dir_ / "map.yaml").string() + " --quiet --out " + out.string() + " " + extra);
  }
  // Every output of one replay: the estimate within tolerance, and the files agree.
  static void check_outputs(const fs::path& out, const std::string& what) {
    double max_err = 0;
    const int n = check_estimate(*stream_, out / "estimate.tum", &max_err);
    std::printf("%s: %d estimate.tum rows after 1 s, max |p - truth| = %.5f m\n", what.c_str(), n, max_err);
    EXPECT_GE(n, 390) << what;  // control steps at the IMU's 100 Hz over 4 s
    EXPECT_LT(max_err, kTolerance_m) << what;
    const nlohmann::json s = nlohmann::json::parse(std::ifstream(out / "summary.json"));
    const auto& in = s["localizer_input"];
    EXPECT_EQ(in["images"], 50) << what;
    EXPECT_EQ(in["frames"], 50) << what;
    EXPECT_GE(in["poses"].get<int>(), 45) << what;
    EXPECT_EQ(in["imu"], 500) << what;
    EXPECT_EQ(in["depth"], 50) << what;
    EXPECT_EQ(in["late"], 0) << what;
    EXPECT_EQ(s["topics"]["/camera/image_raw"]["undecodable"], 0) << what;
    std::ifstream csv(out / "onboard.csv");
    std::string line;
    long rows = -1;  // the header
    while (std::getline(csv, line)) ++rows;
    EXPECT_EQ(rows, s["control_steps"].get<long>()) << what;
    mcap::McapReader r = mcap::McapReader::open(out / "run.mcap");
    r.check_summary();
    std::map<std::string, long> per_topic;
    r.read_messages([&](const mcap::MessageView& m) { ++per_topic[m.channel->topic]; });
    // One Odometry per control step with a valid estimate: per estimate.tum row.
    std::ifstream tum(out / "estimate.tum");
    long tum_rows = -1;  // the comment line
    while (std::getline(tum, line)) ++tum_rows;
    EXPECT_EQ(per_topic["/netpen/estimate"], tum_rows) << what;
    EXPECT_EQ(per_topic["/netpen/localizer/pose"], in["poses"].get<long>()) << what;
    EXPECT_EQ(per_topic["/tf_static"], 1) << what;
  }
  static testing_stream::RenderedStream* stream_;
  static fs::path* dir_;
};
testing_stream::RenderedStream* ReplayBag::stream_ = nullptr;
fs::path* ReplayBag::dir_ = nullptr;

TEST_F(ReplayBag, Ros2McapBagGivesTheTrajectory) {
  const auto r = replay(*dir_ / "stream.mcap", *dir_ / "out2");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("50 images, 50 frames with tags"), std::string::npos) << r.out;
  check_outputs(*dir_ / "out2", "ROS 2 MCAP");
}

TEST_F(ReplayBag, Ros1BagGivesTheSameEstimate) {
  if (!testing::have_python_rosbag()) GTEST_SKIP() << "python3-rosbag not installed";
  const fs::path bag = *dir_ / "stream.bag";
  const std::string cmd = "/usr/bin/python3 " + std::string(NETPEN_TO_ROS1_BAG) + " " +
                          (*dir_ / "dump").string() + " " + bag.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto r = replay(bag, *dir_ / "out1");
  ASSERT_EQ(r.status, 0) << r.out;
  check_outputs(*dir_ / "out1", "ROS 1 (lz4)");
  // The same messages, so the same estimate to the last digit.
  const auto r2 = replay(*dir_ / "stream.mcap", *dir_ / "out2b");
  ASSERT_EQ(r2.status, 0) << r2.out;
  const auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(slurp(*dir_ / "out1" / "estimate.tum"), slurp(*dir_ / "out2b" / "estimate.tum"));
  EXPECT_EQ(slurp(*dir_ / "out1" / "onboard.csv"), slurp(*dir_ / "out2b" / "onboard.csv"));
}

TEST_F(ReplayBag, WrongTopicsAreRefusedWithWhatTheBagHolds) {
  const fs::path bag = *dir_ / "stream.mcap";
  const auto imu_as_image = testing_cli::run_netpen("replay --bag " + bag.string() + " --image-topic /imu/data --camera-info-topic "
                                                    "/camera/camera_info --profile tank --quiet --map " + (*dir_ / "map.yaml").string() +
                                                    " --out " + (*dir_ / "bad").string());
  EXPECT_NE(imu_as_image.status, 0);
  EXPECT_NE(imu_as_image.out.find("--image-topic /imu/data is sensor_msgs/msg/Imu"), std::string::npos) << imu_as_image.out;
  const auto missing = testing_cli::run_netpen("replay --bag " + bag.string() + " --image-topic /camera/image_raw --camera-info-topic "
                                               "/camera/camera_info --imu-topic /mavros/imu/data --profile tank --quiet --map " +
                                               (*dir_ / "map.yaml").string() + " --out " + (*dir_ / "bad").string());
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.out.find("topic /mavros/imu/data is not in the bag; it holds: /camera/camera_info"), std::string::npos)
      << missing.out;
}

}  // namespace
}  // namespace netpen::bag
