#include "netpen/ros2msg/cdr.hpp"

namespace netpen::ros2msg {

CdrWriter::CdrWriter(std::vector<std::uint8_t>& buffer, std::vector<std::size_t>* padding)
    : buf_(buffer), padding_(padding) {
  buf_.clear();
  const std::uint8_t header[kHeader] = {0x00, 0x01, 0x00, 0x00};  // CDR_LE, no options
  append(header, kHeader);
}

CdrReader::CdrReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {
  if (bytes_.size() < CdrWriter::kHeader) {
    fail("shorter than the 4-byte encapsulation header");
    return;
  }
  const unsigned kind = (unsigned{bytes_[0]} << 8) | bytes_[1];
  if (kind != 0x0001) {
    fail(kind == 0x0000 ? "big-endian CDR (encapsulation 00 00) is not supported"
                        : "encapsulation " + std::to_string(kind) + " is not plain little-endian CDR (00 01)");
    return;
  }
  pos_ = CdrWriter::kHeader;
}

void CdrReader::get_bool(bool& v) {
  std::uint8_t b = 0;
  get(b);
  if (!ok()) return;
  if (b > 1) {
    pos_ -= 1;
    return fail("bool byte is " + std::to_string(b) + ", not 0 or 1");
  }
  v = b != 0;
}

void CdrReader::get_string(std::string& s) {
  std::uint32_t n = 0;
  get(n);
  if (!ok()) return;
  if (n == 0) {  // some serializers write an empty string without its NUL
    s.clear();
    return;
  }
  if (n > remaining()) return fail("truncated: string of " + std::to_string(n) + " bytes");
  if (bytes_[pos_ + n - 1] != 0) return fail("string does not end with NUL");
  s.assign(reinterpret_cast<const char*>(bytes_.data() + pos_), n - 1);
  pos_ += n;
}

bool CdrReader::get_count(std::uint32_t& n, std::size_t min_element_bytes) {
  get(n);
  if (!ok()) return false;
  if (min_element_bytes != 0 && n > remaining() / min_element_bytes) {
    fail("sequence of " + std::to_string(n) + " elements does not fit in the " + std::to_string(remaining()) +
         " bytes left");
    return false;
  }
  return true;
}

}  // namespace netpen::ros2msg
