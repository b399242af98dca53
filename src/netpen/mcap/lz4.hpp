#pragma once
// lz4 compression of MCAP chunks: the LZ4 frame format (liblz4's lz4frame), which is what the MCAP
// specification means by compression "lz4" (the Go and C++ MCAP libraries and rosbag2 write it). An
// Lz4Compressor keeps its context and output buffer across calls, so compressing chunk after chunk
// allocates nothing once the buffer has grown.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

struct LZ4F_cctx_s;

namespace netpen::mcap {

class Lz4Compressor {
 public:
  Lz4Compressor();
  ~Lz4Compressor();
  Lz4Compressor(const Lz4Compressor&) = delete;
  Lz4Compressor& operator=(const Lz4Compressor&) = delete;

  // Compresses `in` into one LZ4 frame (with its content size and content checksum); the result is valid
  // until the next call. Throws std::runtime_error on a liblz4 error.
  std::span<const std::uint8_t> compress(std::span<const std::uint8_t> in);

 private:
  LZ4F_cctx_s* ctx_;
  std::vector<std::uint8_t> out_;
};

// Decompresses the LZ4 frame(s) in `in` into `out`, which must come out exactly `expected_size` bytes
// long. LZ4 expands data at most 255-fold, so an `expected_size` beyond that bound of `in` is refused
// before anything is allocated (a record that lies about its size cannot make the reader allocate more
// than the data could expand to). Returns an empty string on success, else what is wrong.
std::string lz4_decompress(std::span<const std::uint8_t> in, std::uint64_t expected_size, std::vector<std::uint8_t>& out);

}  // namespace netpen::mcap
