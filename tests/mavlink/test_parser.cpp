// The stream parser on bad input: garbage, wrong CRC, truncation, unknown ids, signing, lengths,
// MAVLink 1, and a seeded randomized run. It must recover, count by reason, and never crash.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "frame_builders.hpp"
#include "netpen/mavlink/parser.hpp"
#include "sample_values.hpp"

namespace netpen::mavlink {
namespace {

using testing::parse_all;
using testing::raw_v1;
using testing::raw_v2;

std::vector<std::uint8_t> attitude_frame(std::uint8_t seq) {
  Attitude a = testing::sample_message<Attitude>(seq);
  const EncodedFrame f = encode(FrameHeader{seq, 1, 1}, a);
  return {f.view().begin(), f.view().end()};
}

void append(std::vector<std::uint8_t>& out, const std::vector<std::uint8_t>& more) {
  out.insert(out.end(), more.begin(), more.end());
}

TEST(MavlinkParser, SkipsGarbageBetweenFrames) {
  std::vector<std::uint8_t> s = {0x00, 0x55, 0xFD, 0x01};  // including a false start byte, cut short
  append(s, attitude_frame(1));
  append(s, {0xAA, 0xBB, 0xCC});
  append(s, attitude_frame(2));
  Parser p;
  const auto got = parse_all(p, s);
  ASSERT_EQ(got.size(), 2u) << to_string(p.stats());
  EXPECT_EQ(got[0].seq, 1);
  EXPECT_EQ(got[1].seq, 2);
  EXPECT_EQ(p.stats().frames, 2u);
  // The false start reads the next frame's 0xFD as its incompat flags: unknown flags, rejected.
  EXPECT_EQ(p.stats().bad_incompat_flags, 1u);
  EXPECT_EQ(p.stats().rejected(), 1u);
  EXPECT_GT(p.stats().skipped_bytes, 0u);
  EXPECT_EQ(p.pending_bytes(), 0u);
}

TEST(MavlinkParser, WrongCrcIsCountedAndTheNextFrameDecodes) {
  auto bad = attitude_frame(1);
  bad[12] ^= 0x40;  // a payload bit
  std::vector<std::uint8_t> s = bad;
  append(s, attitude_frame(2));
  Parser p;
  const auto got = parse_all(p, s);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].seq, 2);
  EXPECT_EQ(p.stats().bad_crc, 1u);
  // The same flip in the CRC bytes themselves.
  auto bad_crc = attitude_frame(3);
  bad_crc.back() ^= 0x01;
  Parser q;
  EXPECT_TRUE(parse_all(q, bad_crc).empty());
  EXPECT_EQ(q.stats().bad_crc, 1u);
}

TEST(MavlinkParser, TruncatedFrameThenValidFrames) {
  auto cut = attitude_frame(1);
  cut.resize(cut.size() - 9);  // lost its tail
  std::vector<std::uint8_t> s = cut;
  append(s, attitude_frame(2));
  append(s, attitude_frame(3));
  Parser p;
  const auto got = parse_all(p, s);
  ASSERT_EQ(got.size(), 2u) << to_string(p.stats());
  EXPECT_EQ(got[0].seq, 2);
  EXPECT_EQ(got[1].seq, 3);
  EXPECT_EQ(p.stats().bad_crc, 1u);  // the cut frame, completed by the next frame's bytes
  // A frame cut at the very end of the input: counted at finish().
  Parser q;
  auto tail = attitude_frame(4);
  tail.resize(20);
  std::vector<std::uint8_t> t = attitude_frame(5);
  append(t, tail);
  const auto got_q = parse_all(q, t);
  ASSERT_EQ(got_q.size(), 1u);
  EXPECT_EQ(q.stats().truncated, 1u);
  EXPECT_EQ(q.pending_bytes(), 0u);
}

TEST(MavlinkParser, LengthOverflowSwallowingFramesIsUndone) {
  // A corrupted length byte (255) makes the candidate swallow the three frames after it; once the
  // CRC fails the parser searches those bytes again and finds them.
  auto bad = attitude_frame(1);
  bad[1] = 255;
  std::vector<std::uint8_t> s = bad;
  for (std::uint8_t k = 2; k <= 4; ++k) append(s, attitude_frame(k));
  std::vector<std::uint8_t> filler(300, 0x00);  // the candidate needs 267 bytes to be judged
  append(s, filler);
  Parser p;
  const auto got = parse_all(p, s, /*finish=*/false);
  ASSERT_EQ(got.size(), 3u) << to_string(p.stats());
  EXPECT_EQ(got[0].seq, 2);
  EXPECT_EQ(p.stats().bad_crc, 1u);
  // Without the filler, finish() recovers them too (the candidate is counted truncated).
  Parser q;
  std::vector<std::uint8_t> r = bad;
  for (std::uint8_t k = 2; k <= 4; ++k) append(r, attitude_frame(k));
  const auto got_q = parse_all(q, r);
  ASSERT_EQ(got_q.size(), 3u) << to_string(q.stats());
  EXPECT_EQ(q.stats().truncated, 1u);
}

TEST(MavlinkParser, UnknownMessageIdIsCountedAndSkippedWhole) {
  // id 0x0102AB: not in the table. Its payload contains a start byte that must not be parsed.
  const std::vector<std::uint8_t> payload = {0xFD, 0x05, 0x00, 0x00, 0x01, 0x01, 0x01, 0x1E, 0x00, 0x00, 0x42};
  std::vector<std::uint8_t> s = raw_v2(0x0102AB, payload, 0x55);
  append(s, attitude_frame(2));
  append(s, raw_v1(200, payload, 0x00));  // MAVLink 1, id 200: unknown too
  append(s, attitude_frame(3));
  Parser p;
  const auto got = parse_all(p, s);
  ASSERT_EQ(got.size(), 2u) << to_string(p.stats());
  EXPECT_EQ(p.stats().unknown_msgid, 2u);
  EXPECT_EQ(p.stats().bad_crc, 0u);
  EXPECT_EQ(p.stats().skipped_bytes, 0u);
}

TEST(MavlinkParser, SignedFramesAreParsedAndRejected) {
  std::array<std::uint8_t, kMaxPayloadBytes> payload{};
  const std::size_t n = pack_payload(testing::sample_message<Attitude>(0), payload);
  std::vector<std::uint8_t> s = raw_v2(Attitude::kId, std::span<const std::uint8_t>(payload.data(), n), 39, kIncompatSigned);
  EXPECT_EQ(s.size(), kHeaderBytesV2 + n + kCrcBytes + kSignatureBytes);
  append(s, attitude_frame(2));
  Parser p;
  const auto got = parse_all(p, s);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].seq, 2);
  EXPECT_EQ(p.stats().signed_unsupported, 1u);
  EXPECT_EQ(p.stats().bad_crc, 0u);
  ASSERT_TRUE(p.last_signature().has_value());
  EXPECT_EQ(p.last_signature()->link_id, 3);
  EXPECT_EQ(p.last_signature()->timestamp_10us, 0x010203040506ULL);
  EXPECT_EQ(p.last_signature()->signature[0], 0xA0);
  EXPECT_EQ(p.last_signature()->signature[5], 0xA5);
  // Unknown incompat flags: the frame cannot be processed.
  Parser q;
  const auto flagged = raw_v2(Attitude::kId, std::span<const std::uint8_t>(payload.data(), n), 39, 0x02);
  EXPECT_TRUE(parse_all(q, flagged).empty());
  EXPECT_EQ(q.stats().bad_incompat_flags, 1u);
}

TEST(MavlinkParser, MavlinkOneFrames) {
  std::array<std::uint8_t, kMaxPayloadBytes> payload{};
  const Attitude a = testing::sample_message<Attitude>(2);
  const std::size_t n = pack_payload(a, payload);
  std::vector<std::uint8_t> s = raw_v1(Attitude::kId, std::span<const std::uint8_t>(payload.data(), n), 39, 77);
  // v1 has no truncation: a payload shorter than the base fields is malformed.
  append(s, raw_v1(Attitude::kId, std::span<const std::uint8_t>(payload.data(), n - 4), 39));
  Parser p;
  const auto got = parse_all(p, s);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].version, 1);
  EXPECT_EQ(got[0].seq, 77);
  Attitude back;
  ASSERT_TRUE(decode(got[0], back));
  EXPECT_TRUE(testing::same_fields(a, back));
  EXPECT_EQ(p.stats().frames_v1, 1u);
  EXPECT_EQ(p.stats().bad_length, 1u);
}

TEST(MavlinkParser, LongerThanKnownIsDeliveredAndCounted) {
  // A newer definition with 4 more extension bytes: CRC_EXTRA is the same, the frame is good.
  std::array<std::uint8_t, kMaxPayloadBytes> payload{};
  const Attitude a = testing::sample_message<Attitude>(3);
  std::size_t n = pack_payload(a, payload);
  for (int k = 0; k < 4; ++k) payload[n++] = 0x11;
  Parser p;
  const auto got = parse_all(p, raw_v2(Attitude::kId, std::span<const std::uint8_t>(payload.data(), n), 39));
  ASSERT_EQ(got.size(), 1u);
  Attitude back;
  ASSERT_TRUE(decode(got[0], back));
  EXPECT_TRUE(testing::same_fields(a, back));
  EXPECT_EQ(p.stats().longer_than_known, 1u);
}

// Random valid frames of every table message (random payload bytes and lengths).
std::vector<std::uint8_t> random_frame(std::mt19937& rng, std::uint8_t seq) {
  const MessageDef& def = kMessages[std::uniform_int_distribution<std::size_t>(0, kMessageCount - 1)(rng)];
  std::array<std::uint8_t, kMaxPayloadBytes> payload{};
  const std::size_t n = layout_of(def).max_length;
  for (std::size_t k = 0; k < n; ++k) payload[k] = static_cast<std::uint8_t>(rng());
  const EncodedFrame f = encode_frame(FrameHeader{seq, 1, 1}, def, std::span<const std::uint8_t>(payload.data(), n));
  return {f.view().begin(), f.view().end()};
}

TEST(MavlinkParser, SeededRandomizedRobustness) {
  std::mt19937 rng(20261217);
  std::vector<std::uint8_t> stream;
  std::vector<std::vector<std::uint8_t>> sent_valid;  // every valid frame, in order
  std::vector<std::size_t> must_decode;               // indices of those after a quiet gap or a safe frame
  bool after_gap = true;
  std::size_t mutated = 0, garbage_runs = 0;
  for (int k = 0; k < 3000; ++k) {
    const int kind = std::uniform_int_distribution<int>(0, 9)(rng);
    if (kind <= 5) {  // a valid frame
      auto f = random_frame(rng, static_cast<std::uint8_t>(k));
      if (after_gap) must_decode.push_back(sent_valid.size());
      sent_valid.push_back(f);
      append(stream, f);
      // after_gap stays: a frame right after a safe frame is safe too. A frame after noise is not:
      // a false candidate with an unknown id makes the parser skip its whole "length".
    } else if (kind <= 7) {  // a frame with one byte changed, or cut short
      auto f = random_frame(rng, static_cast<std::uint8_t>(k));
      if (kind == 6) {
        f[std::uniform_int_distribution<std::size_t>(0, f.size() - 1)(rng)] ^=
            static_cast<std::uint8_t>(std::uniform_int_distribution<int>(1, 255)(rng));
      } else {
        f.resize(std::uniform_int_distribution<std::size_t>(1, f.size() - 1)(rng));
      }
      append(stream, f);
      ++mutated;
      after_gap = false;
    } else {  // random bytes, rich in start bytes, then sometimes a quiet gap of one maximum frame
      const std::size_t len = std::uniform_int_distribution<std::size_t>(1, 400)(rng);
      for (std::size_t b = 0; b < len; ++b) {
        const int r = std::uniform_int_distribution<int>(0, 15)(rng);
        stream.push_back(r == 0 ? kStxV2 : r == 1 ? kStxV1 : static_cast<std::uint8_t>(rng()));
      }
      ++garbage_runs;
      after_gap = false;
      if (kind == 9) {
        stream.insert(stream.end(), kMaxFrameBytes, 0x00);
        after_gap = true;
      }
    }
  }
  Parser p;
  std::vector<Frame> got;
  std::size_t max_pending = 0;
  // Fed in random chunk sizes, as a socket would.
  std::size_t pos = 0;
  while (pos < stream.size()) {
    const std::size_t n = std::min(stream.size() - pos, std::uniform_int_distribution<std::size_t>(1, 700)(rng));
    p.push(std::span<const std::uint8_t>(stream.data() + pos, n), [&](const Frame& f) { got.push_back(f); });
    max_pending = std::max(max_pending, p.pending_bytes());
    pos += n;
  }
  p.finish([&](const Frame& f) { got.push_back(f); });
  EXPECT_LT(max_pending, kMaxFrameBytes);
  EXPECT_EQ(p.stats().bytes, stream.size());

  // Every delivered frame is one that was sent, in order (no phantom frames).
  std::size_t next_sent = 0;
  std::vector<bool> delivered(sent_valid.size(), false);
  for (const Frame& f : got) {
    bool found = false;
    while (next_sent < sent_valid.size()) {
      const auto& s = sent_valid[next_sent++];
      const bool same = s[1] == f.payload_length && s[4] == f.seq &&
                        std::equal(s.begin() + kHeaderBytesV2, s.begin() + kHeaderBytesV2 + s[1], f.payload.begin());
      if (same) {
        delivered[next_sent - 1] = true;
        found = true;
        break;
      }
    }
    ASSERT_TRUE(found) << "a delivered frame was never sent: " << to_string(view(f));
  }
  std::size_t missing = 0;
  for (const std::size_t i : must_decode) missing += delivered[i] ? 0 : 1;
  EXPECT_EQ(missing, 0u) << "frames lost after a good frame or a quiet gap; " << to_string(p.stats());
  EXPECT_GT(p.stats().bad_crc, 0u);
  EXPECT_GT(p.stats().unknown_msgid, 0u);
  EXPECT_GT(p.stats().truncated + p.stats().bad_crc, mutated / 2);
  std::printf("[ robustness ] %zu bytes, %zu valid frames sent (%zu that must decode), %zu mutated or cut, %zu garbage runs\n"
              "[ robustness ] delivered %zu; %s\n",
              stream.size(), sent_valid.size(), must_decode.size(), mutated, garbage_runs, got.size(),
              to_string(p.stats()).c_str());
}

TEST(MavlinkParser, ByteAtATimeEqualsBuffered) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> s;
  for (int k = 0; k < 50; ++k) {
    append(s, random_frame(rng, static_cast<std::uint8_t>(k)));
    s.push_back(static_cast<std::uint8_t>(rng()));
  }
  Parser a, b;
  const auto all = parse_all(a, s);
  std::vector<Frame> one;
  for (const std::uint8_t byte : s) {
    b.push_byte(byte);
    while (const Frame* f = b.next()) one.push_back(*f);
  }
  ASSERT_EQ(all.size(), one.size());
  for (std::size_t k = 0; k < all.size(); ++k) EXPECT_EQ(all[k].seq, one[k].seq);
  EXPECT_GE(all.size(), 49u);
}

}  // namespace
}  // namespace netpen::mavlink
