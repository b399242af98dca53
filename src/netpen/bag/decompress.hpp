#pragma once
// Chunk decompression for ROS 1 bags: bz2 (libbz2) and lz4 (liblz4's frame format, which ROS's
// roslz4 writes). Each returns false with `error` set when the data is corrupt or does not expand to
// exactly `size` bytes (the size the chunk record states).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace netpen::bag {

bool decompress_bz2(std::span<const std::uint8_t> in, std::size_t size, std::vector<std::uint8_t>& out, std::string& error);
bool decompress_lz4_frame(std::span<const std::uint8_t> in, std::size_t size, std::vector<std::uint8_t>& out,
                          std::string& error);

// Whole-buffer compression, for tests and tools that write bags.
std::vector<std::uint8_t> compress_bz2(std::span<const std::uint8_t> in);
std::vector<std::uint8_t> compress_lz4_frame(std::span<const std::uint8_t> in);

}  // namespace netpen::bag
