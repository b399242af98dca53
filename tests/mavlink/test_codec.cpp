// The MAVLink codec: CRC, the table's derived layout and CRC_EXTRA, typed pack/unpack, truncation.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "frame_builders.hpp"
#include "netpen/mavlink/codec.hpp"
#include "netpen/mavlink/parser.hpp"
#include "sample_values.hpp"

namespace netpen::mavlink {
namespace {

std::span<const std::uint8_t> bytes_of(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(MavlinkCrc, KnownVectors) {
  // CRC-16/MCRF4XX check value, and the empty input leaves the initial value.
  EXPECT_EQ(crc16(bytes_of("123456789")), 0x6F91);
  EXPECT_EQ(crc16({}), 0xFFFF);
  // Byte at a time equals the span form.
  std::uint16_t crc = kCrcInit;
  for (const char c : std::string_view("MAVLink")) crc = crc_accumulate(static_cast<std::uint8_t>(c), crc);
  EXPECT_EQ(crc, crc16(bytes_of("MAVLink")));
  EXPECT_NE(crc16(bytes_of("123456789")), crc16(bytes_of("123456780")));
}

TEST(MavlinkTable, ComputedCrcExtraEqualsTabled) {
  for (const MessageDef& m : kMessages) {
    EXPECT_EQ(compute_crc_extra(m), m.crc_extra) << m.name;
  }
  // Published values, independently known.
  EXPECT_EQ(find_message("HEARTBEAT")->crc_extra, 50);
  EXPECT_EQ(find_message("ATTITUDE")->crc_extra, 39);
  EXPECT_EQ(find_message("COMMAND_LONG")->crc_extra, 152);
}

TEST(MavlinkTable, CrcExtraIsSensitiveToBaseFieldsOnly) {
  const MessageDef& manual = *find_message("MANUAL_CONTROL");
  std::vector<FieldDef> fields(manual.fields.begin(), manual.fields.end());
  const auto crc_with = [&](const std::vector<FieldDef>& f) {
    return compute_crc_extra(MessageDef{manual.id, manual.name, 0, f});
  };
  ASSERT_EQ(crc_with(fields), 243);
  auto renamed = fields;
  renamed[1].name = "xx";
  EXPECT_NE(crc_with(renamed), 243);
  auto retyped = fields;
  retyped[1].type = FieldType::kUint16;
  EXPECT_NE(crc_with(retyped), 243);
  // Extension fields are not hashed: dropping or changing them keeps CRC_EXTRA.
  auto fewer_extensions = fields;
  fewer_extensions.pop_back();
  fewer_extensions.back().type = FieldType::kInt32;
  EXPECT_EQ(crc_with(fewer_extensions), 243);
  // Array lengths are hashed.
  const MessageDef& text = *find_message("STATUSTEXT");
  std::vector<FieldDef> text_fields(text.fields.begin(), text.fields.end());
  text_fields[1].array_length = 49;
  EXPECT_NE(compute_crc_extra(MessageDef{text.id, text.name, 0, text_fields}), text.crc_extra);
}

TEST(MavlinkTable, WireOrderAndLengths) {
  // HEARTBEAT: custom_mode (uint32) first, then the uint8 fields in XML order.
  const MessageDef& hb = *find_message(0);
  const MessageLayout& l = layout_of(hb);
  const std::vector<std::string_view> want = {"custom_mode", "type", "autopilot", "base_mode", "system_status",
                                              "mavlink_version"};
  for (std::size_t w = 0; w < want.size(); ++w) EXPECT_EQ(hb.fields[l.wire_order[w]].name, want[w]);
  EXPECT_EQ(l.base_length, 9u);
  EXPECT_EQ(l.max_length, 9u);
  // MANUAL_CONTROL: 11 base bytes (target after the int16s), extensions unsorted after them.
  const MessageLayout& mc = layout_of(*find_message("MANUAL_CONTROL"));
  EXPECT_EQ(mc.base_length, 11u);
  EXPECT_EQ(mc.max_length, 30u);
  EXPECT_EQ(mc.offset[0], 10u);  // target
  EXPECT_EQ(mc.offset[6], 11u);  // buttons2, the first extension, not aligned
  EXPECT_EQ(mc.offset[7], 13u);  // enabled_extensions (uint8) before s (int16): XML order
  // ODOMETRY: float arrays sort as floats, in XML order among the floats.
  const MessageDef& od = *find_message("ODOMETRY");
  const MessageLayout& ol = layout_of(od);
  EXPECT_EQ(ol.base_length, 230u);
  EXPECT_EQ(ol.max_length, 233u);
  EXPECT_EQ(ol.offset[6], 20u);   // q[4] after time_usec, x, y, z
  EXPECT_EQ(ol.offset[1], 228u);  // frame_id after all floats
}

TEST(MavlinkCodec, EveryTypedMessageRoundTrips) {
  std::size_t messages = 0;
  for_each_message_type([&]<class Msg>() {
    const Msg sent = testing::sample_message<Msg>(1);
    const EncodedFrame frame = encode(FrameHeader{42, 1, 191}, sent);
    Parser parser;
    const std::vector<Frame> got = testing::parse_all(parser, frame.view());
    ASSERT_EQ(got.size(), 1u) << find_message(Msg::kId)->name << ": " << to_string(parser.stats());
    EXPECT_EQ(got[0].msgid, Msg::kId);
    EXPECT_EQ(got[0].seq, 42);
    EXPECT_EQ(got[0].sysid, 1);
    EXPECT_EQ(got[0].compid, 191);
    Msg received{};
    ASSERT_TRUE(decode(got[0], received));
    EXPECT_TRUE(testing::same_fields(sent, received)) << to_string(view(got[0]));
    // Every field is non-zero, so nothing is truncated.
    EXPECT_EQ(got[0].payload_length, layout_of(*find_message(Msg::kId)).max_length);
    Heartbeat other;
    EXPECT_EQ(decode(got[0], other), Msg::kId == Heartbeat::kId);
    ++messages;
  });
  EXPECT_EQ(messages, kMessageCount);
}

TEST(MavlinkCodec, GenericViewNamesEveryField) {
  Attitude a;
  a.time_boot_ms = 123456;
  a.roll = -0.25f;
  a.yawspeed = 1.5f;
  const EncodedFrame frame = encode(FrameHeader{}, a);
  Parser parser;
  const auto got = testing::parse_all(parser, frame.view());
  ASSERT_EQ(got.size(), 1u);
  const MessageView v = view(got[0]);
  ASSERT_EQ(v.fields.size(), 7u);
  EXPECT_EQ(std::get<std::uint64_t>(v.find("time_boot_ms")->values[0]), 123456u);
  EXPECT_EQ(std::get<double>(v.find("roll")->values[0]), -0.25);
  EXPECT_EQ(v.find("nonexistent"), nullptr);
  EXPECT_EQ(to_string(v), "ATTITUDE {time_boot_ms=123456, roll=-0.25, pitch=0, yaw=0, rollspeed=0, pitchspeed=0, yawspeed=1.5}");

  StatusText t;
  t.severity = 4;
  set_text(t.text, "Depth \"hold\"");
  const auto tf = testing::parse_all(parser, encode(FrameHeader{}, t).view());
  ASSERT_EQ(tf.size(), 1u);
  EXPECT_EQ(view(tf[0]).find("text")->text, "Depth \"hold\"");
  EXPECT_EQ(to_string(view(tf[0])), "STATUSTEXT {severity=4, text=\"Depth \\\"hold\\\"\", id=0, chunk_seq=0}");
  StatusText back;
  ASSERT_TRUE(decode(tf[0], back));
  EXPECT_EQ(text_of(back.text), "Depth \"hold\"");
  // A full 50-character text has no NUL and is read whole.
  set_text(t.text, std::string(60, 'x'));
  EXPECT_EQ(text_of(t.text).size(), 50u);
}

TEST(MavlinkCodec, TrailingZerosAreTruncatedAndZeroExtendedOnReceive) {
  ManualControl m;
  m.target = 1;
  m.x = 500;
  m.z = 500;  // ArduSub's neutral throttle
  const EncodedFrame frame = encode(FrameHeader{}, m);
  // Wire: x y z r buttons (int16/uint16, 10 bytes) then target; all extensions zero: 11 bytes.
  EXPECT_EQ(frame.bytes[1], 11);
  EXPECT_EQ(frame.size, kHeaderBytesV2 + 11 + kCrcBytes);
  m.target = 0;
  EXPECT_EQ(encode(FrameHeader{}, m).bytes[1], 6);  // up to z, the last non-zero byte
  m.z = 0;
  m.x = 0;
  EXPECT_EQ(encode(FrameHeader{}, m).bytes[1], 1);  // the first byte is never cut

  // An extension set: the payload reaches it, and the receiver reads it back.
  ManualControl ext;
  ext.target = 1;
  ext.buttons2 = 0x8001;
  ext.enabled_extensions = 0x03;
  ext.s = -321;
  const EncodedFrame with_ext = encode(FrameHeader{}, ext);
  EXPECT_EQ(with_ext.bytes[1], 16);  // through s (offset 14, 2 bytes)
  Parser parser;
  const auto got = testing::parse_all(parser, with_ext.view());
  ASSERT_EQ(got.size(), 1u);
  ManualControl back;
  ASSERT_TRUE(decode(got[0], back));
  EXPECT_TRUE(testing::same_fields(ext, back));
}

TEST(MavlinkCodec, OlderSenderWithoutExtensionsReadsZeros) {
  // A SCALED_IMU2 from a sender whose definition predates `temperature`: 22 bytes, v2.
  ScaledImu2 imu = testing::sample_message<ScaledImu2>(0);
  std::array<std::uint8_t, kMaxPayloadBytes> payload{};
  pack_payload(imu, payload);
  const auto frame = testing::raw_v2(ScaledImu2::kId, std::span<const std::uint8_t>(payload.data(), 22), 76);
  Parser parser;
  const auto got = testing::parse_all(parser, frame);
  ASSERT_EQ(got.size(), 1u);
  ScaledImu2 back;
  ASSERT_TRUE(decode(got[0], back));
  EXPECT_EQ(back.zmag, imu.zmag);
  EXPECT_EQ(back.temperature, 0);
  EXPECT_NE(imu.temperature, 0);
}

}  // namespace
}  // namespace netpen::mavlink
