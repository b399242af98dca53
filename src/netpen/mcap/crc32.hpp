#pragma once
// CRC-32 as MCAP uses it (IEEE 802.3, reflected polynomial 0xEDB88320, initial value and final XOR
// 0xFFFFFFFF; the same as zlib's crc32). Incremental: feed a running value back in, starting from 0.
//   crc32(crc32(0, a), b) == crc32(0, a + b)
#include <cstddef>
#include <cstdint>

namespace netpen::mcap {

std::uint32_t crc32(std::uint32_t crc, const void* data, std::size_t n);

}  // namespace netpen::mcap
