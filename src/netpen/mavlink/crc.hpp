#pragma once
// The CRC of MAVLink frames: CRC-16/MCRF4XX (the "X.25" CRC of the MAVLink documentation), polynomial
// 0x1021 reflected, initial value 0xFFFF, no final XOR. "123456789" gives 0x6F91.
#include <cstdint>
#include <span>
#include <string_view>

namespace netpen::mavlink {

inline constexpr std::uint16_t kCrcInit = 0xFFFF;

// Folds one byte into a running CRC.
constexpr std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc) {
  std::uint8_t t = static_cast<std::uint8_t>(byte ^ static_cast<std::uint8_t>(crc & 0xFF));
  t = static_cast<std::uint8_t>(t ^ static_cast<std::uint8_t>(t << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (t << 8) ^ (t << 3) ^ (t >> 4));
}

constexpr std::uint16_t crc_accumulate(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  for (const std::uint8_t b : bytes) crc = crc_accumulate(b, crc);
  return crc;
}

constexpr std::uint16_t crc_accumulate(std::string_view text, std::uint16_t crc) {
  for (const char c : text) crc = crc_accumulate(static_cast<std::uint8_t>(c), crc);
  return crc;
}

constexpr std::uint16_t crc16(std::span<const std::uint8_t> bytes) { return crc_accumulate(bytes, kCrcInit); }

static_assert(crc_accumulate(std::string_view("123456789"), kCrcInit) == 0x6F91);

}  // namespace netpen::mavlink
