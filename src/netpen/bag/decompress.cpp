#include "netpen/bag/decompress.hpp"

#include <bzlib.h>
#include <lz4frame.h>

#include <memory>
#include <stdexcept>

namespace netpen::bag {

namespace {
const char* bz2_error(int rc) {
  switch (rc) {
    case BZ_OUTBUFF_FULL: return "expands to more bytes than the chunk states";
    case BZ_DATA_ERROR: return "corrupt bz2 data (BZ_DATA_ERROR)";
    case BZ_DATA_ERROR_MAGIC: return "not bz2 data (BZ_DATA_ERROR_MAGIC)";
    case BZ_UNEXPECTED_EOF: return "bz2 data ends early (BZ_UNEXPECTED_EOF)";
    case BZ_MEM_ERROR: return "out of memory (BZ_MEM_ERROR)";
    default: return "bz2 error";
  }
}
}  // namespace

bool decompress_bz2(std::span<const std::uint8_t> in, std::size_t size, std::vector<std::uint8_t>& out, std::string& error) {
  out.resize(size);
  // libbz2 wants a non-null destination even for an empty one.
  std::uint8_t dummy = 0;
  unsigned int got = static_cast<unsigned int>(size);
  const int rc = BZ2_bzBuffToBuffDecompress(size ? reinterpret_cast<char*>(out.data()) : reinterpret_cast<char*>(&dummy), &got,
                                            const_cast<char*>(reinterpret_cast<const char*>(in.data())),
                                            static_cast<unsigned int>(in.size()), 0, 0);
  if (rc != BZ_OK) {
    error = bz2_error(rc);
    return false;
  }
  if (got != size) {
    error = "bz2 data expands to " + std::to_string(got) + " bytes, the chunk states " + std::to_string(size);
    return false;
  }
  return true;
}

bool decompress_lz4_frame(std::span<const std::uint8_t> in, std::size_t size, std::vector<std::uint8_t>& out,
                          std::string& error) {
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) {
    error = "cannot create an lz4 decompression context";
    return false;
  }
  const std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx(raw, LZ4F_freeDecompressionContext);
  out.resize(size);
  std::size_t in_pos = 0, out_pos = 0;
  for (;;) {
    std::size_t src = in.size() - in_pos, dst = size - out_pos;
    const std::size_t rc = LZ4F_decompress(ctx.get(), out.data() + out_pos, &dst, in.data() + in_pos, &src, nullptr);
    if (LZ4F_isError(rc)) {
      error = std::string("corrupt lz4 data (") + LZ4F_getErrorName(rc) + ")";
      return false;
    }
    in_pos += src;
    out_pos += dst;
    if (rc == 0) break;  // frame complete
    if (src == 0 && dst == 0) {
      error = out_pos == size ? "lz4 data expands to more bytes than the chunk states (" + std::to_string(size) + ")"
                              : "lz4 data ends early (" + std::to_string(out_pos) + " of " + std::to_string(size) + " bytes)";
      return false;
    }
  }
  if (out_pos != size) {
    error = "lz4 data expands to " + std::to_string(out_pos) + " bytes, the chunk states " + std::to_string(size);
    return false;
  }
  return true;
}

std::vector<std::uint8_t> compress_bz2(std::span<const std::uint8_t> in) {
  std::vector<std::uint8_t> out(in.size() + in.size() / 100 + 600);
  unsigned int n = static_cast<unsigned int>(out.size());
  const int rc = BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(out.data()), &n,
                                          const_cast<char*>(reinterpret_cast<const char*>(in.data())),
                                          static_cast<unsigned int>(in.size()), 9, 0, 0);
  if (rc != BZ_OK) throw std::runtime_error(std::string("bz2 compression failed: ") + bz2_error(rc));
  out.resize(n);
  return out;
}

std::vector<std::uint8_t> compress_lz4_frame(std::span<const std::uint8_t> in) {
  std::vector<std::uint8_t> out(LZ4F_compressFrameBound(in.size(), nullptr));
  const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
  if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
  out.resize(n);
  return out;
}

}  // namespace netpen::bag
