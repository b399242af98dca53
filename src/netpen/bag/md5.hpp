#pragma once
// MD5 (RFC 1321), only for ROS 1 message md5sums (a type fingerprint, not security).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace netpen::bag {

std::array<std::uint8_t, 16> md5(std::string_view data);
// 32 lower-case hex digits.
std::string md5_hex(std::string_view data);

}  // namespace netpen::bag
