#include "netpen/mcap/lz4.hpp"

#include <lz4frame.h>

#include <memory>
#include <stdexcept>

namespace netpen::mcap {

Lz4Compressor::Lz4Compressor() : ctx_(nullptr) {
  if (LZ4F_isError(LZ4F_createCompressionContext(&ctx_, LZ4F_VERSION))) throw std::runtime_error("lz4: cannot create a compression context");
}

Lz4Compressor::~Lz4Compressor() { LZ4F_freeCompressionContext(ctx_); }

std::span<const std::uint8_t> Lz4Compressor::compress(std::span<const std::uint8_t> in) {
  LZ4F_preferences_t prefs{};
  prefs.frameInfo.contentSize = in.size();
  prefs.frameInfo.contentChecksumFlag = LZ4F_contentChecksumEnabled;
  prefs.compressionLevel = 0;  // the fast default
  const std::size_t bound = LZ4F_compressFrameBound(in.size(), &prefs);
  if (out_.size() < bound) out_.resize(bound);
  // One frame through the context (begin, update, end): liblz4's public streaming API.
  std::size_t n = 0;
  const auto step = [&](std::size_t rc) {
    if (LZ4F_isError(rc)) throw std::runtime_error(std::string("lz4 compression failed: ") + LZ4F_getErrorName(rc));
    n += rc;
  };
  step(LZ4F_compressBegin(ctx_, out_.data(), out_.size(), &prefs));
  step(LZ4F_compressUpdate(ctx_, out_.data() + n, out_.size() - n, in.data(), in.size(), nullptr));
  step(LZ4F_compressEnd(ctx_, out_.data() + n, out_.size() - n, nullptr));
  return {out_.data(), n};
}

std::string lz4_decompress(std::span<const std::uint8_t> in, std::uint64_t expected_size, std::vector<std::uint8_t>& out) {
  // A frame's header is at least 7 bytes; each compressed byte yields at most 255 bytes.
  if (expected_size > 255 * static_cast<std::uint64_t>(in.size()) + 64)
    return "lz4 data of " + std::to_string(in.size()) + " bytes cannot expand to the stated " + std::to_string(expected_size);
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) return "cannot create an lz4 decompression context";
  const std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx(raw, LZ4F_freeDecompressionContext);
  const std::size_t size = static_cast<std::size_t>(expected_size);
  out.resize(size);
  std::size_t in_pos = 0, out_pos = 0;
  while (in_pos < in.size()) {
    std::size_t src = in.size() - in_pos, dst = size - out_pos;
    const std::size_t rc = LZ4F_decompress(ctx.get(), out.data() + out_pos, &dst, in.data() + in_pos, &src, nullptr);
    if (LZ4F_isError(rc)) return std::string("corrupt lz4 data (") + LZ4F_getErrorName(rc) + ")";
    in_pos += src;
    out_pos += dst;
    if (rc == 0) continue;  // a frame ended; another may follow
    if (src == 0 && dst == 0) {
      return out_pos == size ? "lz4 data expands to more bytes than the chunk states (" + std::to_string(size) + ")"
                             : "lz4 data ends early (" + std::to_string(out_pos) + " of " + std::to_string(size) + " bytes)";
    }
  }
  if (out_pos != size) return "lz4 data expands to " + std::to_string(out_pos) + " bytes, the chunk states " + std::to_string(size);
  return {};
}

}  // namespace netpen::mcap
