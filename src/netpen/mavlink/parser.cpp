#include "netpen/mavlink/parser.hpp"

#include <algorithm>
#include <cstdio>

namespace netpen::mavlink {

std::string to_string(const ParserStats& s) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "bytes %llu, frames %llu (v1 %llu, longer_than_known %llu), skipped_bytes %llu, bad_crc %llu, "
                "unknown_msgid %llu, bad_length %llu, bad_incompat_flags %llu, signed_unsupported %llu, "
                "truncated %llu",
                static_cast<unsigned long long>(s.bytes), static_cast<unsigned long long>(s.frames),
                static_cast<unsigned long long>(s.frames_v1), static_cast<unsigned long long>(s.longer_than_known),
                static_cast<unsigned long long>(s.skipped_bytes), static_cast<unsigned long long>(s.bad_crc),
                static_cast<unsigned long long>(s.unknown_msgid), static_cast<unsigned long long>(s.bad_length),
                static_cast<unsigned long long>(s.bad_incompat_flags),
                static_cast<unsigned long long>(s.signed_unsupported), static_cast<unsigned long long>(s.truncated));
  return buf;
}

void Parser::push_byte(std::uint8_t byte) {
  ++stats_.bytes;
  if (size_ == buffer_.size()) {
    // Only reachable if the caller pushes without draining next(): the oldest byte goes.
    ++stats_.skipped_bytes;
    drop_front(1);
  }
  buffer_[size_++] = byte;
}

void Parser::drop_front(std::size_t n) {
  n = std::min(n, size_);
  std::copy(buffer_.begin() + static_cast<std::ptrdiff_t>(n), buffer_.begin() + static_cast<std::ptrdiff_t>(size_),
            buffer_.begin());
  size_ -= n;
}

const Frame* Parser::next() {
  // Every pass drops at least one byte or returns, so this loop runs at most size_ + 1 times.
  while (size_ > 0) {
    std::size_t start = 0;
    while (start < size_ && buffer_[start] != kStxV2 && buffer_[start] != kStxV1) ++start;
    if (start > 0) {
      stats_.skipped_bytes += start;
      drop_front(start);
      continue;
    }
    const bool v2 = buffer_[0] == kStxV2;
    if (size_ < (v2 ? 3u : 2u)) {  // the length (and v2 flags) not yet here
      if (!draining_) return nullptr;
      ++stats_.truncated;
      ++stats_.skipped_bytes;
      drop_front(1);
      continue;
    }
    const std::size_t payload_length = buffer_[1];
    const std::uint8_t incompat = v2 ? buffer_[2] : 0;
    const bool is_signed = (incompat & kIncompatSigned) != 0;
    const std::size_t header = v2 ? kHeaderBytesV2 : kHeaderBytesV1;
    const std::size_t total = header + payload_length + kCrcBytes + (is_signed ? kSignatureBytes : 0);
    if (size_ < total) {
      if (!draining_) return nullptr;
      ++stats_.truncated;
      ++stats_.skipped_bytes;
      drop_front(1);
      continue;
    }

    if ((incompat & ~kIncompatSigned) != 0) {
      ++stats_.bad_incompat_flags;
      ++stats_.skipped_bytes;
      drop_front(1);
      continue;
    }
    const std::uint32_t msgid = v2 ? static_cast<std::uint32_t>(buffer_[7]) | (static_cast<std::uint32_t>(buffer_[8]) << 8) |
                                         (static_cast<std::uint32_t>(buffer_[9]) << 16)
                                   : buffer_[5];
    const MessageDef* def = find_message(msgid);
    if (def == nullptr) {
      ++stats_.unknown_msgid;
      drop_front(total);
      continue;
    }
    std::uint16_t crc = crc_accumulate(std::span<const std::uint8_t>(buffer_.data() + 1, header - 1 + payload_length), kCrcInit);
    crc = crc_accumulate(def->crc_extra, crc);
    const std::uint16_t wire_crc = static_cast<std::uint16_t>(buffer_[header + payload_length] |
                                                              (buffer_[header + payload_length + 1] << 8));
    if (crc != wire_crc) {
      ++stats_.bad_crc;
      ++stats_.skipped_bytes;
      drop_front(1);
      continue;
    }
    if (is_signed) {
      const std::uint8_t* s = buffer_.data() + header + payload_length + kCrcBytes;
      Signature sig;
      sig.link_id = s[0];
      for (std::size_t b = 0; b < 6; ++b) sig.timestamp_10us |= static_cast<std::uint64_t>(s[1 + b]) << (8 * b);
      std::copy_n(s + 7, 6, sig.signature.begin());
      last_signature_ = sig;
      ++stats_.signed_unsupported;
      drop_front(total);
      continue;
    }
    const MessageLayout& layout = layout_of(*def);
    if (!v2 && payload_length < layout.base_length) {
      ++stats_.bad_length;
      drop_front(total);
      continue;
    }
    frame_.version = v2 ? 2 : 1;
    frame_.incompat_flags = incompat;
    frame_.compat_flags = v2 ? buffer_[3] : 0;
    frame_.seq = buffer_[v2 ? 4 : 2];
    frame_.sysid = buffer_[v2 ? 5 : 3];
    frame_.compid = buffer_[v2 ? 6 : 4];
    frame_.msgid = msgid;
    frame_.payload_length = payload_length;
    frame_.def = def;
    std::copy_n(buffer_.begin() + static_cast<std::ptrdiff_t>(header), payload_length, frame_.payload.begin());
    std::fill(frame_.payload.begin() + static_cast<std::ptrdiff_t>(payload_length), frame_.payload.end(), std::uint8_t{0});
    ++stats_.frames;
    if (!v2) ++stats_.frames_v1;
    if (payload_length > layout.max_length) ++stats_.longer_than_known;
    drop_front(total);
    return &frame_;
  }
  return nullptr;
}

}  // namespace netpen::mavlink
