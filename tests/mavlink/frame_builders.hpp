#pragma once
// Hand-built frames for the tests: any flags, lengths, ids and CRC_EXTRA, including the ones netpen
// itself never sends (MAVLink 1, signed, unknown ids).
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "netpen/mavlink/parser.hpp"

namespace netpen::mavlink::testing {

inline std::vector<std::uint8_t> raw_v2(std::uint32_t msgid, std::span<const std::uint8_t> payload,
                                        std::uint8_t crc_extra, std::uint8_t incompat = 0, std::uint8_t seq = 7) {
  std::vector<std::uint8_t> f;
  f.reserve(kHeaderBytesV2 + payload.size() + kCrcBytes + kSignatureBytes);
  const std::uint8_t header[kHeaderBytesV2] = {kStxV2, static_cast<std::uint8_t>(payload.size()), incompat, 0, seq, 1, 1,
                                               static_cast<std::uint8_t>(msgid & 0xFF),
                                               static_cast<std::uint8_t>((msgid >> 8) & 0xFF),
                                               static_cast<std::uint8_t>((msgid >> 16) & 0xFF)};
  for (const std::uint8_t b : header) f.push_back(b);  // (push_back: GCC 12 misreads std::copy here)
  for (const std::uint8_t b : payload) f.push_back(b);
  std::uint16_t crc = crc_accumulate(std::span<const std::uint8_t>(f.data() + 1, f.size() - 1), kCrcInit);
  crc = crc_accumulate(crc_extra, crc);
  f.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  if (incompat & kIncompatSigned) {
    // link id 3, timestamp 0x0000_0102_0304_0506 (10 us units), signature bytes 0xA0..0xA5
    const std::uint8_t sig[13] = {3, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01, 0xA0, 0xA1, 0xA2, 0xA3, 0xA4, 0xA5};
    for (const std::uint8_t b : sig) f.push_back(b);
  }
  return f;
}

inline std::vector<std::uint8_t> raw_v1(std::uint8_t msgid, std::span<const std::uint8_t> payload, std::uint8_t crc_extra,
                                        std::uint8_t seq = 9) {
  std::vector<std::uint8_t> f;
  f.reserve(kHeaderBytesV1 + payload.size() + kCrcBytes + kSignatureBytes);
  const std::uint8_t header[kHeaderBytesV1] = {kStxV1, static_cast<std::uint8_t>(payload.size()), seq, 1, 1, msgid};
  for (const std::uint8_t b : header) f.push_back(b);  // (push_back: GCC 12 misreads std::copy here)
  for (const std::uint8_t b : payload) f.push_back(b);
  std::uint16_t crc = crc_accumulate(std::span<const std::uint8_t>(f.data() + 1, f.size() - 1), kCrcInit);
  crc = crc_accumulate(crc_extra, crc);
  f.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  return f;
}

// Every frame a parser delivers from `bytes` (then finish()), copied.
inline std::vector<Frame> parse_all(Parser& parser, std::span<const std::uint8_t> bytes, bool finish = true) {
  std::vector<Frame> out;
  parser.push(bytes, [&](const Frame& f) { out.push_back(f); });
  if (finish) parser.finish([&](const Frame& f) { out.push_back(f); });
  return out;
}

}  // namespace netpen::mavlink::testing
