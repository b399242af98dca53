#pragma once
// MAVLink frames and payloads, without I/O.
//
// Wire format (MAVLink 2): 0xFD, payload length, incompat flags, compat flags, seq, sysid, compid,
// msgid (24 bits, little-endian), payload, CRC-16 (little-endian) over everything after 0xFD followed
// by the message's CRC_EXTRA, and a 13-byte signature when incompat flag 0x01 is set. MAVLink 1: 0xFE,
// length, seq, sysid, compid, msgid (8 bits), payload, CRC. Payload fields are little-endian, in wire
// order (definitions.hpp).
//
// Sending: encode() writes the full payload through the table and truncates the trailing zero bytes
// (never the first byte), as MAVLink 2 requires. Receiving: a Frame's payload is zero-extended to
// 255 bytes, so a truncated payload, or an older sender without extension fields, reads as zeros.
// netpen sends MAVLink 2 only and never signs.
#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "netpen/mavlink/messages.hpp"

namespace netpen::mavlink {

inline constexpr std::uint8_t kStxV1 = 0xFE;
inline constexpr std::uint8_t kStxV2 = 0xFD;
inline constexpr std::size_t kHeaderBytesV1 = 6;   // STX included
inline constexpr std::size_t kHeaderBytesV2 = 10;  // STX included
inline constexpr std::size_t kCrcBytes = 2;
inline constexpr std::size_t kSignatureBytes = 13;
inline constexpr std::uint8_t kIncompatSigned = 0x01;
inline constexpr std::size_t kMaxFrameBytes = kHeaderBytesV2 + kMaxPayloadBytes + kCrcBytes + kSignatureBytes;

// Who sends: the header fields a sender chooses.
struct FrameHeader {
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
};

// One encoded frame, no allocation.
struct EncodedFrame {
  std::array<std::uint8_t, kMaxFrameBytes> bytes{};
  std::size_t size = 0;
  std::span<const std::uint8_t> view() const { return {bytes.data(), size}; }
};

// The 13 bytes after a signed frame's CRC.
struct Signature {
  std::uint8_t link_id = 0;
  std::uint64_t timestamp_10us = 0;  // 48 bits: 10 us units since 2015-01-01 00:00 UTC
  std::array<std::uint8_t, 6> signature{};
};

// A received frame whose CRC checked out, for a message of the table.
struct Frame {
  std::uint8_t version = 2;  // 1 (0xFE) or 2 (0xFD)
  std::uint8_t incompat_flags = 0;
  std::uint8_t compat_flags = 0;
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint32_t msgid = 0;
  std::size_t payload_length = 0;                        // bytes on the wire
  std::array<std::uint8_t, kMaxPayloadBytes> payload{};  // zero-extended past payload_length
  const MessageDef* def = nullptr;                       // never null in a frame from the Parser
};

namespace detail {

template <class T>
void put_le(std::uint8_t* p, T v) {
  if constexpr (std::is_same_v<T, float>) {
    put_le(p, std::bit_cast<std::uint32_t>(v));
  } else if constexpr (std::is_same_v<T, double>) {
    put_le(p, std::bit_cast<std::uint64_t>(v));
  } else {
    using U = std::make_unsigned_t<T>;
    const U u = static_cast<U>(v);
    for (std::size_t b = 0; b < sizeof(T); ++b) p[b] = static_cast<std::uint8_t>(u >> (8 * b));
  }
}

template <class T>
T get_le(const std::uint8_t* p) {
  if constexpr (std::is_same_v<T, float>) {
    return std::bit_cast<float>(get_le<std::uint32_t>(p));
  } else if constexpr (std::is_same_v<T, double>) {
    return std::bit_cast<double>(get_le<std::uint64_t>(p));
  } else {
    using U = std::make_unsigned_t<T>;
    U u = 0;
    for (std::size_t b = 0; b < sizeof(T); ++b) u = static_cast<U>(u | (static_cast<U>(p[b]) << (8 * b)));
    return static_cast<T>(u);
  }
}

template <class Member>
void put_member(std::uint8_t* p, const Member& m) {
  if constexpr (ArrayTraits<Member>::kIsArray) {
    using E = typename ArrayTraits<Member>::Element;
    for (std::size_t k = 0; k < m.size(); ++k) put_le<E>(p + k * sizeof(E), m[k]);
  } else {
    put_le<Member>(p, m);
  }
}

template <class Member>
void get_member(const std::uint8_t* p, Member& m) {
  if constexpr (ArrayTraits<Member>::kIsArray) {
    using E = typename ArrayTraits<Member>::Element;
    for (std::size_t k = 0; k < m.size(); ++k) m[k] = get_le<E>(p + k * sizeof(E));
  } else {
    m = get_le<Member>(p);
  }
}

}  // namespace detail

// Writes msg's full (untruncated) payload, each field at its table offset. Returns its length.
template <class Msg>
std::size_t pack_payload(const Msg& msg, std::span<std::uint8_t, kMaxPayloadBytes> payload) {
  constexpr std::size_t kIndex = message_index(Msg::kId);
  static_assert(kIndex < kMessageCount, "message not in the table");
  const MessageLayout& layout = kLayouts[kIndex];
  std::fill(payload.begin(), payload.end(), std::uint8_t{0});
  std::size_t i = 0;
  Msg::for_each_field(msg, [&](std::string_view, const auto& member) {
    detail::put_member(payload.data() + layout.offset[i], member);
    ++i;
  });
  return layout.max_length;
}

// Reads msg from a zero-extended payload, each field from its table offset.
template <class Msg>
void unpack_payload(std::span<const std::uint8_t, kMaxPayloadBytes> payload, Msg& msg) {
  constexpr std::size_t kIndex = message_index(Msg::kId);
  static_assert(kIndex < kMessageCount, "message not in the table");
  const MessageLayout& layout = kLayouts[kIndex];
  std::size_t i = 0;
  Msg::for_each_field(msg, [&](std::string_view, auto& member) {
    detail::get_member(payload.data() + layout.offset[i], member);
    ++i;
  });
}

// The MAVLink 2 frame of a payload of message `def`: the payload's trailing zero bytes are cut (the
// first byte is kept). `payload` is at most 255 bytes.
EncodedFrame encode_frame(const FrameHeader& header, const MessageDef& def, std::span<const std::uint8_t> payload);

// msg as a MAVLink 2 frame.
template <class Msg>
EncodedFrame encode(const FrameHeader& header, const Msg& msg) {
  std::array<std::uint8_t, kMaxPayloadBytes> payload{};
  const std::size_t n = pack_payload(msg, payload);
  return encode_frame(header, *find_message(Msg::kId), std::span<const std::uint8_t>(payload.data(), n));
}

// Reads frame into msg. False (msg untouched) if the frame carries another message.
template <class Msg>
bool decode(const Frame& frame, Msg& msg) {
  if (frame.msgid != Msg::kId) return false;
  unpack_payload(std::span<const std::uint8_t, kMaxPayloadBytes>(frame.payload), msg);
  return true;
}

// ---- The generic view: every field by name, for logs and tests. ----

using FieldScalar = std::variant<std::int64_t, std::uint64_t, double>;  // signed, unsigned, float/double

struct FieldValue {
  const FieldDef* def = nullptr;
  std::vector<FieldScalar> values;  // one per element (one for a scalar); empty for a char field
  std::string text;                 // a char field, up to its first NUL
};

struct MessageView {
  const MessageDef* def = nullptr;
  std::vector<FieldValue> fields;  // XML order
  const FieldValue* find(std::string_view name) const;
};

// Every field of a zero-extended payload of message `def`.
MessageView view(const MessageDef& def, std::span<const std::uint8_t, kMaxPayloadBytes> payload);
inline MessageView view(const Frame& frame) {
  return view(*frame.def, std::span<const std::uint8_t, kMaxPayloadBytes>(frame.payload));
}

// "NAME {field=value, array=[a, b], text=\"...\"}", floats with 9 significant digits (round-trips).
std::string to_string(const MessageView& message);

}  // namespace netpen::mavlink
