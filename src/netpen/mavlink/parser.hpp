#pragma once
// A MAVLink stream parser: bytes in, checked frames out. Never throws on wire input, holds at most one
// frame's bytes (kMaxFrameBytes), and resynchronises after anything.
//
// Each candidate starts at a 0xFD or 0xFE byte; once its whole length has arrived it is judged:
//  - a v2 frame with an incompat flag other than "signed" (0x01): bad_incompat_flags; only the start
//    byte is dropped and the bytes after it are searched again;
//  - a message id netpen does not implement: its CRC cannot be checked (CRC_EXTRA unknown), so it is
//    counted as unknown_msgid and skipped whole, as other MAVLink parsers do;
//  - a CRC mismatch: bad_crc; only the start byte is dropped, so frames that a corrupt or truncated
//    candidate swallowed are still found;
//  - a signed frame (CRC good): signature read into last_signature(), counted as signed_unsupported,
//    dropped (netpen holds no signing key);
//  - a v1 frame shorter than the message's non-extension fields: bad_length, dropped;
//  - otherwise a Frame. A v2 payload longer than the message as netpen knows it (a newer definition
//    with more extension fields) is delivered, its known fields decoded, and counted longer_than_known.
// A truncated frame shows as a bad_crc once the bytes after it complete the candidate, or as
// truncated when finish() finds it incomplete at the end of the input; finish() then searches the
// bytes after its start again, so frames it had swallowed are still delivered.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "netpen/mavlink/codec.hpp"

namespace netpen::mavlink {

struct ParserStats {
  std::uint64_t bytes = 0;               // bytes pushed
  std::uint64_t frames = 0;              // frames delivered
  std::uint64_t frames_v1 = 0;           // of which MAVLink 1
  std::uint64_t longer_than_known = 0;   // of which carried more payload than netpen's definition
  std::uint64_t skipped_bytes = 0;       // bytes that started no candidate, or a rejected one's start byte
  std::uint64_t bad_crc = 0;
  std::uint64_t unknown_msgid = 0;
  std::uint64_t bad_length = 0;
  std::uint64_t bad_incompat_flags = 0;
  std::uint64_t signed_unsupported = 0;
  std::uint64_t truncated = 0;
  // Rejected candidates, all reasons.
  std::uint64_t rejected() const {
    return bad_crc + unknown_msgid + bad_length + bad_incompat_flags + signed_unsupported + truncated;
  }
};

// "frames 12 (v1 0), bad_crc 1, unknown_msgid 3, ..." : every counter, for logs and summaries.
std::string to_string(const ParserStats& stats);

class Parser {
 public:
  // Feeds bytes; calls on_frame(const Frame&) for each frame, in order. The Frame is valid during the
  // call only.
  template <class OnFrame>
  void push(std::span<const std::uint8_t> bytes, OnFrame&& on_frame) {
    for (const std::uint8_t b : bytes) {
      push_byte(b);
      while (const Frame* f = next()) on_frame(*f);
    }
  }

  // The byte-at-a-time form: push_byte(), then next() until it returns nullptr. The pointer is valid
  // until the next call on the parser.
  void push_byte(std::uint8_t byte);
  const Frame* next();

  // End of input: every incomplete candidate left is counted as truncated and its start byte
  // dropped; complete frames found in the rest are passed to on_frame. The parser is then empty.
  template <class OnFrame>
  void finish(OnFrame&& on_frame) {
    draining_ = true;
    while (const Frame* f = next()) on_frame(*f);
    draining_ = false;
  }

  const ParserStats& stats() const { return stats_; }
  const std::optional<Signature>& last_signature() const { return last_signature_; }
  std::size_t pending_bytes() const { return size_; }

 private:
  void drop_front(std::size_t n);

  std::array<std::uint8_t, kMaxFrameBytes> buffer_{};
  std::size_t size_ = 0;
  Frame frame_{};
  ParserStats stats_{};
  std::optional<Signature> last_signature_;
  bool draining_ = false;  // inside finish()
};

}  // namespace netpen::mavlink
