#pragma once
// Little-endian field encoding shared by the MCAP writer and reader (module-internal).
#include <bit>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <vector>

namespace netpen::mcap::detail {

static_assert(std::endian::native == std::endian::little, "netpen's MCAP code assumes a little-endian host");

// Appends fields to a byte buffer; the buffer keeps its capacity across clear(), so steady-state use
// does not allocate.
inline void put_bytes(std::vector<std::uint8_t>& b, const void* p, std::size_t n) {
  if (n == 0) return;
  const std::size_t at = b.size();
  b.resize(at + n);
  std::memcpy(b.data() + at, p, n);
}
template <class T>
void put(std::vector<std::uint8_t>& b, T v) {
  put_bytes(b, &v, sizeof v);
}
inline void put_string(std::vector<std::uint8_t>& b, std::string_view s) {
  put<std::uint32_t>(b, static_cast<std::uint32_t>(s.size()));
  put_bytes(b, s.data(), s.size());
}
// Writes a record prefix with a zero length; finish_record() fills the length in.
inline std::size_t begin_record(std::vector<std::uint8_t>& b, std::uint8_t opcode) {
  const std::size_t at = b.size();
  put<std::uint8_t>(b, opcode);
  put<std::uint64_t>(b, 0);
  return at;
}
inline void finish_record(std::vector<std::uint8_t>& b, std::size_t at) {
  const std::uint64_t len = b.size() - at - 9;
  std::memcpy(b.data() + at + 1, &len, 8);
}

}  // namespace netpen::mcap::detail
