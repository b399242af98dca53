#pragma once
// zstd compression of MCAP chunks (libzstd). A ZstdCompressor keeps its context and output buffer
// across calls, so compressing chunk after chunk allocates nothing once the buffer has grown.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

struct ZSTD_CCtx_s;
struct ZSTD_DCtx_s;

namespace netpen::mcap {

class ZstdCompressor {
 public:
  explicit ZstdCompressor(int level);
  ~ZstdCompressor();
  ZstdCompressor(const ZstdCompressor&) = delete;
  ZstdCompressor& operator=(const ZstdCompressor&) = delete;

  // Compresses `in` into one zstd frame (with its content size); the result is valid until the next call.
  // Throws std::runtime_error on a libzstd error.
  std::span<const std::uint8_t> compress(std::span<const std::uint8_t> in);

 private:
  ZSTD_CCtx_s* ctx_;
  int level_;
  std::vector<std::uint8_t> out_;
};

// Decompresses zstd frames in `in` into `out`, which must come out exactly `expected_size` bytes long.
// Memory grows with the bytes actually produced (never past expected_size), so a record that lies about
// its size cannot make the reader allocate more than the data really expands to. Returns an empty string
// on success, else what is wrong.
std::string zstd_decompress(std::span<const std::uint8_t> in, std::uint64_t expected_size,
                            std::vector<std::uint8_t>& out);

}  // namespace netpen::mcap
