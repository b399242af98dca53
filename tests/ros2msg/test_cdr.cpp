#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fill.hpp"
#include "netpen/ros2msg/messages.hpp"

namespace netpen::ros2msg {
namespace {

std::vector<std::uint8_t> hex(const std::string& h) {
  std::vector<std::uint8_t> b;
  for (std::size_t i = 0; i + 1 < h.size(); i += 2) b.push_back(static_cast<std::uint8_t>(std::stoi(h.substr(i, 2), nullptr, 16)));
  return b;
}

// Bytes as rosbag2 recorded them (test_bag_mcap.mcap), written out here so the test runs without it.
TEST(Cdr, EncodesKnownMessagesAsRos2Does) {
  std_msgs::String s{"Hello, ROS2!"};
  std::vector<std::uint8_t> out;
  encode(s, out);
  EXPECT_EQ(out, hex("000100000d00000048656c6c6f2c20524f53322100"));

  // Header + string child_frame_id + doubles: the doubles align to 8 counted after the 4-byte header.
  geometry_msgs::TransformStamped t;
  t.header.stamp = {1749315324, 3};
  t.header.frame_id = "test_frame";  // 11 bytes with NUL: ends at 23, one pad byte
  t.child_frame_id = "base_link";    // 10 bytes: ends at 38, two pad bytes to 40
  t.transform.translation = {1, 2, 3};
  encode(t, out);
  std::vector<std::size_t> pad;
  encode(t, out, &pad);
  EXPECT_EQ(pad, (std::vector<std::size_t>{4 + 23, 4 + 38, 4 + 39}));
  EXPECT_EQ(out.size(), 4u + 40 + 7 * 8);
  geometry_msgs::TransformStamped back;
  ASSERT_TRUE(decode(out, back)) << decode(out, back).message();
  EXPECT_EQ(back.child_frame_id, "base_link");
  EXPECT_EQ(back.transform.translation.z, 3.0);
  EXPECT_EQ(back.transform.rotation.w, 1.0);
}

TEST(Cdr, EveryTypeRoundTripsAndRejectsEveryTruncation) {
  int types = 0;
  for_each_message_type([&]<class T>() {
    SCOPED_TRACE(std::string(T::kTypeName));
    ++types;
    const T msg = test::filled<T>();
    std::vector<std::uint8_t> a, b;
    encode(msg, a);
    T back{};
    const CdrStatus st = decode(a, back);
    ASSERT_TRUE(st) << st.message();
    encode(back, b);
    EXPECT_EQ(a, b);
    EXPECT_EQ(test::to_json(back), test::to_json(msg));
    // Every shorter buffer either fails or (cut only in trailing alignment, impossible here) decodes.
    for (std::size_t n = 0; n < a.size(); ++n) {
      T t{};
      const CdrStatus s = decode(std::span<const std::uint8_t>(a.data(), n), t);
      EXPECT_FALSE(s) << "truncated to " << n << " of " << a.size();
      if (!s) {
        EXPECT_LE(s.offset, n);
      }
    }
  });
  EXPECT_EQ(types, 57);  // ros2msg/messages.hpp: AllMessageTypes
}

TEST(Cdr, MalformedBytesGiveErrorsNotCrashes) {
  std::vector<std::uint8_t> b = hex("00010000ffffffff");  // a sequence count of 4 billion
  nav_msgs::Path p;
  CdrStatus s = decode(b, p);
  EXPECT_FALSE(s);
  b = hex("00000000");
  s = decode(b, p);
  EXPECT_FALSE(s);
  EXPECT_NE(s.what.find("big-endian"), std::string::npos);
  b = hex("0001000005000000616263646500");  // string without NUL at its end
  std_msgs::String str;
  s = decode(b, str);
  EXPECT_FALSE(s);
  EXPECT_NE(s.what.find("NUL"), std::string::npos) << s.message();
  std_msgs::Bool flag;
  EXPECT_FALSE(decode(hex("0001000002"), flag));
  EXPECT_TRUE(decode(hex("0001000001"), flag));
  EXPECT_TRUE(flag.data);
  std_msgs::Float64 f;
  EXPECT_FALSE(decode(hex("000100000000000000000000000000000000000000000000"), f)) << "too many trailing bytes";

  // Seeded mutations of every type's encoding: decode may fail, never crash or over-allocate.
  std::mt19937 rng(5);
  for_each_message_type([&]<class T>() {
    std::vector<std::uint8_t> a;
    encode(test::filled<T>(), a);
    for (int i = 0; i < 300; ++i) {
      auto m = a;
      for (int e = 0; e < 3; ++e) m[4 + rng() % (m.size() - 4)] = static_cast<std::uint8_t>(rng());
      T t{};
      const CdrStatus st = decode(m, t);
      if (!st) {
        EXPECT_LE(st.offset, m.size());
      }
    }
  });
}

TEST(Schema, TextMatchesTheNormalizedRosForm) {
  EXPECT_EQ(schema_text<geometry_msgs::Point>(), "float64 x\nfloat64 y\nfloat64 z\n");
  const std::string sep(80, '=');
  EXPECT_EQ(schema_text<std_msgs::Header>(),
            "builtin_interfaces/Time stamp\nstring frame_id\n" + sep + "\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n");
  const std::string diag = schema_text<diagnostic_msgs::DiagnosticArray>();
  EXPECT_NE(diag.find("MSG: diagnostic_msgs/DiagnosticStatus\nbyte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\nbyte level\nstring name\n"),
            std::string::npos)
      << diag;
  EXPECT_NE(diag.find("diagnostic_msgs/KeyValue[] values\n"), std::string::npos);
  // Each dependency once, even when used by several fields (Marker uses Point, Pose, ColorRGBA...).
  const std::string marker = schema_text<visualization_msgs::MarkerArray>();
  std::size_t n = 0;
  for (std::size_t at = marker.find("MSG: geometry_msgs/Point\n"); at != std::string::npos; at = marker.find("MSG: geometry_msgs/Point\n", at + 1)) ++n;
  EXPECT_EQ(n, 1u);
  EXPECT_NE(marker.find("MSG: builtin_interfaces/Duration\n"), std::string::npos);
}

}  // namespace
}  // namespace netpen::ros2msg
