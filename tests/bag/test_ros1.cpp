// The ROS 1 side of the bag module: MD5, ROS 1 serialization, Ros1BagReader on TagSLAM's real bags
// (values from python3-rosbag at development time), rosbag's bz2 and lz4 chunks, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <set>
#include <tuple>

#include "bag_test_util.hpp"
#include "netpen/bag/bag_source.hpp"
#include "netpen/bag/md5.hpp"
#include "netpen/bag/ros1_msgs.hpp"
#include "netpen/bag/typed_decode.hpp"

namespace netpen::bag {
namespace {

using namespace testing;

TEST(Md5, Rfc1321Vectors) {
  EXPECT_EQ(md5_hex(""), "d41d8cd98f00b204e9800998ecf8427e");
  EXPECT_EQ(md5_hex("abc"), "900150983cd24fb0d6963f7d28e17f72");
  EXPECT_EQ(md5_hex("message digest"), "f96b697d7cb7938d525a2f31aaf161d0");
  EXPECT_EQ(md5_hex("12345678901234567890123456789012345678901234567890123456789012345678901234567890"),
            "57edf4a22be3c955ac49da2e2107b67a");
}

// The md5sums genmsg gives (python3-sensor-msgs' _md5sum; the TagSLAM bags' connection records).
TEST(Ros1Msgs, Md5sumsAreGenmsgs) {
  EXPECT_EQ(ros1::md5sum<ros1::std_msgs::Header>(), "2176decaecbce78abc3b96ef049fabed");
  EXPECT_EQ(ros1::md5sum<ros1::sensor_msgs::Image>(), "060021388200f6f0f447d0fcd9c64743");
  EXPECT_EQ(ros1::md5sum<ros1::sensor_msgs::CompressedImage>(), "8f7a12909da2c9d3332d540a0977563f");
  EXPECT_EQ(ros1::md5sum<ros1::sensor_msgs::CameraInfo>(), "c9a58c1b0b154e0e6da7578cb991d214");
  EXPECT_EQ(ros1::md5sum<ros1::sensor_msgs::RegionOfInterest>(), "bdb633039d588fcccb441a4d43ccfe09");
  EXPECT_EQ(ros1::md5sum<ros1::sensor_msgs::Imu>(), "6a62c6daae103f4ff57a132d6f95cec2");
  EXPECT_EQ(ros1::md5sum<ros1::sensor_msgs::FluidPressure>(), "804dc5cea1c5306d6a2eb80b9833befe");
  EXPECT_EQ(ros1::md5sum<ros1::apriltag_msgs::ApriltagArrayStamped>(), "179c9ccf1becf89d2541dd94fbd5accd");
  // As TagSLAM's test_22 bag (a RealSense T265's odometry) records it.
  EXPECT_EQ(ros1::md5sum<ros1::nav_msgs::Odometry>(), "cd5e73d190d741a2f92e81eda573aca7");
  EXPECT_EQ(ros1::md5_text<ros1::std_msgs::Header>(), "uint32 seq\ntime stamp\nstring frame_id");
}

TEST(Ros1Msgs, SerializationIsPackedLittleEndian) {
  ros1::std_msgs::Header h;
  h.seq = 1;
  h.stamp = {2, 3};
  h.frame_id = "ab";
  std::vector<std::uint8_t> b;
  ros1::encode(h, b);
  const std::vector<std::uint8_t> want = {1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 2, 0, 0, 0, 'a', 'b'};
  EXPECT_EQ(b, want);
  ros1::sensor_msgs::FluidPressure p;
  p.header = h;
  p.fluid_pressure = 1.5;
  ros1::encode(p, b);
  ASSERT_EQ(b.size(), 18u + 16u);  // no alignment before the doubles
  double v = 0;
  std::memcpy(&v, b.data() + 18, 8);
  EXPECT_EQ(v, 1.5);
}

template <class T>
void round_trip_and_truncations(const T& msg) {
  std::vector<std::uint8_t> a, b;
  ros1::encode(msg, a);
  T back{};
  const auto st = ros1::decode(a, back);
  ASSERT_TRUE(st) << st.message();
  ros1::encode(back, b);
  EXPECT_EQ(a, b);
  for (std::size_t n = 0; n < a.size(); ++n) {
    T t{};
    EXPECT_FALSE(ros1::decode(std::span<const std::uint8_t>(a.data(), n), t)) << T::kTypeName << " cut to " << n;
  }
  a.push_back(0);
  T t{};
  EXPECT_FALSE(ros1::decode(a, t)) << "a trailing byte";
}

TEST(Ros1Msgs, EveryTypeRoundTripsAndRejectsEveryTruncation) {
  ros1::sensor_msgs::Image im;
  im.header.frame_id = "cam";
  im.height = 2, im.width = 3, im.step = 3, im.encoding = "mono8", im.data = {1, 2, 3, 4, 5, 6};
  round_trip_and_truncations(im);
  ros1::sensor_msgs::CompressedImage ci;
  ci.format = "png";
  ci.data = {9, 8, 7};
  round_trip_and_truncations(ci);
  ros1::sensor_msgs::CameraInfo info;
  info.distortion_model = "plumb_bob";
  info.D = {0.1, 0.2, 0.3, 0.4, 0.5};
  info.K[0] = 500;
  info.roi.do_rectify = true;
  round_trip_and_truncations(info);
  ros1::sensor_msgs::Imu imu;
  imu.angular_velocity.z = 0.5;
  round_trip_and_truncations(imu);
  ros1::sensor_msgs::FluidPressure fp;
  fp.fluid_pressure = 2e5;
  round_trip_and_truncations(fp);
  ros1::apriltag_msgs::ApriltagArrayStamped tags;
  tags.apriltags.resize(2);
  tags.apriltags[1].family = "mit";
  tags.apriltags[1].corners[3].y = 7;
  round_trip_and_truncations(tags);
  // A count larger than the bytes left is refused before anything is allocated.
  const std::vector<std::uint8_t> huge = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xff, 0xff, 0xff, 0x7f};
  ros1::apriltag_msgs::ApriltagArrayStamped t;
  const auto st = ros1::decode(huge, t);
  EXPECT_FALSE(st);
  EXPECT_NE(st.what.find("does not fit"), std::string::npos) << st.message();
}

struct Frame {
  std::string topic;
  Time t = 0;
  DetectionFrame f;
};
std::vector<Frame> read_detections(BagSource& b) {
  std::vector<std::string> topics;
  for (const auto& t : b.topics()) topics.push_back(t.topic);
  std::vector<Frame> out;
  b.read(topics, [&](const BagMessage& m) {
    Frame fr{m.topic->topic, m.log_time_ns, {}};
    std::string error;
    EXPECT_TRUE(decode_detections(m, fr.f, error)) << error;
    out.push_back(fr);
  });
  return out;
}

// Equal messages; messages with equal receive times may come in another topic order (a rewritten bag
// holds them in another file order), so both sides are ordered by (time, topic) first.
bool same(std::vector<Frame> a, std::vector<Frame> b) {
  if (a.size() != b.size()) return false;
  const auto order = [](const Frame& x, const Frame& y) { return std::tie(x.t, x.topic) < std::tie(y.t, y.topic); };
  std::stable_sort(a.begin(), a.end(), order);
  std::stable_sort(b.begin(), b.end(), order);
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].topic != b[i].topic || a[i].t != b[i].t || a[i].f.capture_stamp != b[i].f.capture_stamp ||
        a[i].f.tags.size() != b[i].f.tags.size())
      return false;
    for (std::size_t k = 0; k < a[i].f.tags.size(); ++k) {
      if (a[i].f.tags[k].id != b[i].f.tags[k].id || a[i].f.tags[k].corners_px != b[i].f.tags[k].corners_px) return false;
    }
  }
  return true;
}

class TagslamBag : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(tagslam_dir())) GTEST_SKIP() << tagslam_dir() << " is absent: TagSLAM bag tests skipped";
    dir_ = temp_dir("ros1");
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  fs::path dir_;
};

TEST_F(TagslamBag, Test1MatchesRosbag) {
  const auto b = open_bag(tagslam_bag("test_1", dir_));
  ASSERT_EQ(b->topics().size(), 1u);
  const TopicInfo& t = b->topics()[0];
  EXPECT_EQ(t.topic, "/pg_16061245/tags");
  EXPECT_EQ(t.type, "apriltag_msgs/ApriltagArrayStamped");
  EXPECT_EQ(t.md5sum, "179c9ccf1becf89d2541dd94fbd5accd");
  EXPECT_EQ(t.count, 269u);
  EXPECT_EQ(t.first_ns, 1530823153817865226);
  EXPECT_EQ(t.last_ns, 1530823231623671894);
  EXPECT_EQ(kind_of(t), MessageKind::kTagDetections);
  EXPECT_TRUE(b->problems().empty());
  EXPECT_NE(b->format().find("read through its index"), std::string::npos) << b->format();
  const auto frames = read_detections(*b);
  ASSERT_EQ(frames.size(), 269u);
  std::size_t with_tags = 0, tags = 0;
  std::set<int> ids;
  const Frame* first = nullptr;
  const Frame* last = nullptr;
  for (const auto& f : frames) {
    if (f.f.tags.empty()) continue;
    ++with_tags;
    tags += f.f.tags.size();
    for (const auto& o : f.f.tags) ids.insert(o.id);
    if (!first) first = &f;
    last = &f;
  }
  EXPECT_EQ(with_tags, 228u);
  EXPECT_EQ(tags, 772u);
  EXPECT_EQ(ids, (std::set<int>{0, 1, 2, 3}));
  ASSERT_TRUE(first && last);
  // python3-rosbag: first message with tags, apriltags[0]; netpen corner k = message corner 3 - k.
  EXPECT_EQ(first->t, 1530823161850206112);
  EXPECT_EQ(first->f.capture_stamp, 1530733615822419998);
  EXPECT_EQ(first->f.delivery_stamp, 1530823161850206112);
  ASSERT_EQ(first->f.tags.size(), 1u);
  EXPECT_EQ(first->f.tags[0].id, 2);
  EXPECT_EQ(first->f.tags[0].hamming, 2);
  EXPECT_EQ(first->f.tags[0].corners_px[3], Eigen::Vector2d(690.9837646484383, 505.288391113282));
  EXPECT_EQ(first->f.tags[0].corners_px[0], Eigen::Vector2d(718.7940673828128, 500.2049560546867));
  EXPECT_EQ(last->t, 1530823223882551833);
  EXPECT_EQ(last->f.capture_stamp, 1530733677919803154);
  ASSERT_EQ(last->f.tags.size(), 2u);
  EXPECT_EQ(last->f.tags[0].id, 1);
  EXPECT_EQ(last->f.tags[1].id, 2);
  EXPECT_EQ(last->f.tags[0].corners_px[3], Eigen::Vector2d(661.2438964843747, 606.6740112304682));
  EXPECT_EQ(last->f.tags[0].corners_px[2], Eigen::Vector2d(653.0307617187505, 654.6861572265623));
  EXPECT_EQ(last->f.tags[0].corners_px[1], Eigen::Vector2d(701.9538574218753, 666.210815429688));
  EXPECT_EQ(last->f.tags[0].corners_px[0], Eigen::Vector2d(711.8343505859373, 617.1365356445314));
}

TEST_F(TagslamBag, Test7MatchesRosbag) {
  const auto b = open_bag(tagslam_bag("test_7", dir_));
  ASSERT_EQ(b->topics().size(), 4u);
  for (const auto& t : b->topics()) EXPECT_EQ(t.count, 454u) << t.topic;
  EXPECT_EQ(b->topics()[0].topic, "/quadruple/bottom_left/tags");
  const auto frames = read_detections(*b);
  ASSERT_EQ(frames.size(), 4u * 454u);
  EXPECT_EQ(frames.front().t, 1532561773088213013);
  EXPECT_EQ(frames.front().topic, "/quadruple/bottom_left/tags");
  EXPECT_EQ(frames.back().t, 1532561868653073704);
  EXPECT_EQ(frames.back().topic, "/quadruple/top_right/tags");
  EXPECT_TRUE(std::is_sorted(frames.begin(), frames.end(), [](const Frame& a, const Frame& x) { return a.t < x.t; }));
  std::size_t tags = 0;
  std::set<int> ids;
  const Frame* first = nullptr;
  const Frame* last = nullptr;
  for (const auto& f : frames) {
    tags += f.f.tags.size();
    for (const auto& o : f.f.tags) ids.insert(o.id);
    if (f.f.tags.empty()) continue;
    if (!first) first = &f;
    last = &f;
  }
  EXPECT_EQ(tags, 3235u);
  EXPECT_EQ(ids, (std::set<int>{0, 1, 4, 5, 6, 7, 10, 11, 13}));
  ASSERT_TRUE(first && last);
  EXPECT_EQ(first->topic, "/quadruple/top_left/tags");
  EXPECT_EQ(first->t, 1532561786951084651);
  ASSERT_EQ(first->f.tags.size(), 3u);
  EXPECT_EQ(first->f.tags[0].id, 13);
  EXPECT_EQ(first->f.tags[2].id, 7);
  EXPECT_EQ(first->f.tags[0].corners_px[3], Eigen::Vector2d(715.3638916015625, 467.00347900390625));
  EXPECT_EQ(first->f.tags[0].corners_px[0], Eigen::Vector2d(693.9931640625, 489.1479187011719));
  EXPECT_EQ(last->t, 1532561861131337424);
  ASSERT_EQ(last->f.tags.size(), 4u);
  EXPECT_EQ(last->f.tags[0].id, 4);
  EXPECT_EQ(last->f.tags[0].corners_px[3], Eigen::Vector2d(612.6251831054688, 351.0957946777344));
  EXPECT_EQ(last->f.tags[0].corners_px[1], Eigen::Vector2d(613.599365234375, 424.86029052734375));
}

TEST_F(TagslamBag, Bz2AndLz4ChunksFromRosbagReadTheSame) {
  if (!have_python_rosbag()) GTEST_SKIP() << "python3-rosbag is absent: it writes the bz2 and lz4 bags";
  const fs::path plain = tagslam_bag("test_7", dir_);
  const auto reference = read_detections(*open_bag(plain));
  for (const std::string c : {"bz2", "lz4"}) {
    const fs::path p = dir_ / ("test_7_" + c + ".bag");
    ASSERT_TRUE(rosbag_rewrite(plain, p, c));
    Ros1BagReader r = Ros1BagReader::open(p);
    EXPECT_GT(r.chunk_count(), 10u) << c;
    ASSERT_EQ(r.compression().size(), 1u);
    EXPECT_EQ(r.compression().begin()->first, c);
    EXPECT_LT(r.compression().begin()->second.compressed_bytes, r.compression().begin()->second.uncompressed_bytes);
    const auto b = open_bag(p);
    EXPECT_TRUE(b->problems().empty());
    EXPECT_TRUE(same(read_detections(*b), reference)) << c;
  }
}

TEST_F(TagslamBag, WithoutItsIndexTheBagIsReadByALinearScan) {
  if (!have_python_rosbag()) GTEST_SKIP() << "python3-rosbag is absent: it writes the chunked bag";
  const fs::path plain = tagslam_bag("test_1", dir_), lz4 = dir_ / "test_1_lz4.bag";
  ASSERT_TRUE(rosbag_rewrite(plain, lz4, "lz4"));
  const auto reference = read_detections(*open_bag(plain));
  std::vector<std::uint8_t> bytes = read_bytes(lz4);
  // The bag header's index_pos field: cut the file there (the index section gone).
  const Ros1BagReader full = Ros1BagReader::open(lz4);
  ASSERT_TRUE(full.used_index());
  const std::string key = "index_pos=";
  const auto at = std::search(bytes.begin(), bytes.end(), key.begin(), key.end()) - bytes.begin() + key.size();
  std::uint64_t index_pos = 0;
  std::memcpy(&index_pos, bytes.data() + at, 8);
  ASSERT_LT(index_pos, bytes.size());
  std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(index_pos));
  write_bytes(dir_ / "no_index.bag", cut);
  {
    const auto b = open_bag(dir_ / "no_index.bag");
    ASSERT_EQ(b->problems().size(), 1u);
    EXPECT_NE(b->problems()[0].find("linear scan"), std::string::npos) << b->problems()[0];
    EXPECT_NE(b->problems()[0].find(": offset "), std::string::npos);
    EXPECT_NE(b->format().find("linear scan"), std::string::npos);
    EXPECT_TRUE(same(read_detections(*b), reference)) << "every chunk is complete";
  }
  // index_pos 0 (a recorder that never closed the bag): the same.
  std::memset(bytes.data() + at, 0, 8);
  write_bytes(dir_ / "unclosed.bag", bytes);
  {
    const auto b = open_bag(dir_ / "unclosed.bag");
    ASSERT_EQ(b->problems().size(), 1u);
    EXPECT_NE(b->problems()[0].find("never closed"), std::string::npos) << b->problems()[0];
    EXPECT_TRUE(same(read_detections(*b), reference));
  }
  // Truncated inside the data: the complete chunks before the cut are read, and it says so.
  cut.resize(index_pos / 2);
  write_bytes(dir_ / "truncated.bag", cut);
  const auto b = open_bag(dir_ / "truncated.bag");
  const auto frames = read_detections(*b);
  ASSERT_EQ(b->problems().size(), 2u);
  EXPECT_NE(b->problems()[0].find("outside the file"), std::string::npos) << b->problems()[0];
  EXPECT_NE(b->problems()[1].find("truncated record"), std::string::npos) << b->problems()[1];
  EXPECT_NE(b->problems()[1].find("complete chunk(s) before it were read"), std::string::npos) << b->problems()[1];
  EXPECT_GT(frames.size(), 50u);
  EXPECT_LT(frames.size(), 269u);
  EXPECT_TRUE(same(frames, std::vector<Frame>(reference.begin(), reference.begin() + static_cast<std::ptrdiff_t>(frames.size()))));
}

TEST_F(TagslamBag, ACorruptBz2ChunkIsReportedSkippedAndCounted) {
  if (!have_python_rosbag()) GTEST_SKIP() << "python3-rosbag is absent: it writes the bz2 bag";
  const fs::path plain = tagslam_bag("test_1", dir_), bz = dir_ / "test_1_bz2.bag";
  ASSERT_TRUE(rosbag_rewrite(plain, bz, "bz2"));
  const auto reference = read_detections(*open_bag(plain));
  std::vector<std::uint8_t> bytes = read_bytes(bz);
  // The third chunk's bz2 stream: its "BZh9" magic, damaged 200 bytes in.
  const std::string magic = "BZh9";
  auto it = bytes.begin();
  for (int k = 0; k < 3; ++k) it = std::search(it + (k ? 1 : 0), bytes.end(), magic.begin(), magic.end());
  ASSERT_NE(it, bytes.end());
  for (int k = 0; k < 8; ++k) it[200 + k] ^= 0x5a;
  write_bytes(dir_ / "corrupt.bag", bytes);
  for (bool use_index : {true, false}) {
    if (!use_index) {  // the same damage found by the linear scan
      const std::string key = "index_pos=";
      const auto at = std::search(bytes.begin(), bytes.end(), key.begin(), key.end()) - bytes.begin() + key.size();
      std::memset(bytes.data() + at, 0, 8);
      write_bytes(dir_ / "corrupt.bag", bytes);
    }
    const auto b = open_bag(dir_ / "corrupt.bag");
    const auto frames = read_detections(*b);
    const auto problems = b->problems();
    ASSERT_EQ(problems.size(), use_index ? 1u : 2u);
    EXPECT_NE(problems.back().find("bz2"), std::string::npos) << problems.back();
    EXPECT_NE(problems.back().find("skipped"), std::string::npos) << problems.back();
    Ros1BagReader r = Ros1BagReader::open(dir_ / "corrupt.bag");
    r.read_messages({}, [](const Ros1Message&) {});
    EXPECT_EQ(r.corrupt_chunks(), 1u);
    EXPECT_LT(frames.size(), reference.size());
    EXPECT_GT(frames.size(), reference.size() - 60);
    // Every message read is one of the real ones.
    std::size_t k = 0;
    for (const auto& f : frames) {
      while (k < reference.size() && reference[k].t != f.t) ++k;
      ASSERT_LT(k, reference.size());
      EXPECT_TRUE(same({f}, {reference[k]}));
    }
  }
}

TEST_F(TagslamBag, BadRequestsGiveClearErrors) {
  const fs::path plain = tagslam_bag("test_1", dir_);
  {
    const auto b = open_bag(plain);
    try {
      b->read({"/camera/image_raw"}, [](const BagMessage&) {});
      FAIL() << "no error for a topic the bag does not hold";
    } catch (const BagError& e) {
      EXPECT_NE(std::string(e.what()).find("topic /camera/image_raw is not in the bag; it holds: /pg_16061245/tags "
                                           "(apriltag_msgs/ApriltagArrayStamped)"),
                std::string::npos)
          << e.what();
    }
    // The detections topic asked for as an image or an IMU: the decoder says what it is.
    b->read({"/pg_16061245/tags"}, [](const BagMessage& m) {
      BagImage im;
      ImuSample s;
      std::string error;
      EXPECT_FALSE(decode_image(m, im, error));
      EXPECT_NE(error.find("is apriltag_msgs/ApriltagArrayStamped, not sensor_msgs/Image"), std::string::npos) << error;
      EXPECT_FALSE(decode_imu(m, s, error));
    });
  }
  // Another definition under the same type name (its md5sum changed): refused, loudly.
  std::vector<std::uint8_t> bytes = read_bytes(plain);
  const std::string md5 = "md5sum=179c9ccf";
  int patched = 0;
  for (auto it = bytes.begin(); (it = std::search(it, bytes.end(), md5.begin(), md5.end())) != bytes.end(); ++it) {
    it[7] = '2';
    ++patched;
  }
  EXPECT_EQ(patched, 2);  // the connection record in the chunk and in the index
  write_bytes(dir_ / "other_md5.bag", bytes);
  const auto b = open_bag(dir_ / "other_md5.bag");
  int refused = 0;
  b->read({"/pg_16061245/tags"}, [&](const BagMessage& m) {
    DetectionFrame f;
    std::string error;
    if (!decode_detections(m, f, error)) ++refused;
    if (refused == 1) {
      EXPECT_NE(error.find("md5sum 279c9ccf1becf89d2541dd94fbd5accd is not the definition netpen decodes"), std::string::npos)
          << error;
    }
  });
  EXPECT_EQ(refused, 269);
  // The .bag.bz2 itself, or any other file: not a bag.
  try {
    open_bag(tagslam_dir() / "test_1" / "tag_detections.bag.bz2");
    FAIL();
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("bzip2-compressed file, not a bag"), std::string::npos) << e.what();
  }
  try {
    open_bag(tagslam_dir() / "test_1" / "cameras.yaml");
    FAIL();
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("cameras.yaml: offset 0: neither a ROS 1 bag"), std::string::npos) << e.what();
  }
  // Cut inside the bag header record: nothing can be read, an error.
  bytes.resize(100);
  write_bytes(dir_ / "stub.bag", bytes);
  EXPECT_THROW(open_bag(dir_ / "stub.bag"), BagError);
}

}  // namespace
}  // namespace netpen::bag
