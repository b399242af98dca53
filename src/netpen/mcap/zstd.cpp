#include "netpen/mcap/zstd.hpp"

#include <algorithm>
#include <memory>
#include <stdexcept>

#include <zstd.h>

namespace netpen::mcap {

ZstdCompressor::ZstdCompressor(int level) : ctx_(ZSTD_createCCtx()), level_(level) {
  if (!ctx_) throw std::runtime_error("zstd: cannot create a compression context");
}

ZstdCompressor::~ZstdCompressor() { ZSTD_freeCCtx(ctx_); }

std::span<const std::uint8_t> ZstdCompressor::compress(std::span<const std::uint8_t> in) {
  const std::size_t bound = ZSTD_compressBound(in.size());
  if (out_.size() < bound) out_.resize(bound);
  const std::size_t n = ZSTD_compressCCtx(ctx_, out_.data(), out_.size(), in.data(), in.size(), level_);
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: compression failed: ") + ZSTD_getErrorName(n));
  return {out_.data(), n};
}

std::string zstd_decompress(std::span<const std::uint8_t> in, std::uint64_t expected_size,
                            std::vector<std::uint8_t>& out) {
  out.clear();
  if (expected_size > out.max_size()) return "uncompressed size " + std::to_string(expected_size) + " is too large";
  std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> ctx(ZSTD_createDCtx(), &ZSTD_freeDCtx);
  if (!ctx) return "zstd: cannot create a decompression context";
  // Start from what the input can plausibly expand to; grow (bounded by expected_size) only as needed.
  const std::uint64_t first = std::min<std::uint64_t>(expected_size, std::uint64_t{in.size()} * 8 + 4096);
  out.resize(static_cast<std::size_t>(first));
  ZSTD_inBuffer src{in.data(), in.size(), 0};
  std::size_t produced = 0;
  bool done = false;
  while (true) {
    if (produced == out.size()) {
      if (out.size() == expected_size) break;
      out.resize(static_cast<std::size_t>(std::min<std::uint64_t>(expected_size, std::uint64_t{out.size()} * 2)));
    }
    ZSTD_outBuffer dst{out.data(), out.size(), produced};
    const std::size_t in_before = src.pos;
    const std::size_t r = ZSTD_decompressStream(ctx.get(), &dst, &src);
    if (ZSTD_isError(r)) return std::string("zstd: ") + ZSTD_getErrorName(r);
    const bool progressed = dst.pos != produced || src.pos != in_before;
    produced = dst.pos;
    if (r == 0 && src.pos == src.size) {  // every frame complete and the input used up
      done = true;
      break;
    }
    if (!progressed) return "zstd: the compressed data ends in the middle of a frame";
  }
  // The output holds expected_size bytes: the data must end here, with nothing more to produce.
  while (!done) {
    std::uint8_t probe = 0;
    ZSTD_outBuffer dst{&probe, 1, 0};
    const std::size_t in_before = src.pos;
    const std::size_t r = ZSTD_decompressStream(ctx.get(), &dst, &src);
    if (ZSTD_isError(r)) return std::string("zstd: ") + ZSTD_getErrorName(r);
    if (dst.pos != 0)
      return "decompresses to more than the recorded uncompressed size " + std::to_string(expected_size);
    if (r == 0 && src.pos == src.size) done = true;
    else if (src.pos == in_before) return "zstd: the compressed data ends in the middle of a frame";
  }
  if (produced != expected_size)
    return "decompresses to " + std::to_string(produced) + " bytes, the chunk records " + std::to_string(expected_size);
  out.resize(produced);
  return {};
}

}  // namespace netpen::mcap
