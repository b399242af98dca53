// Fuzz target: the MAVLink stream parser (mavlink::Parser) and the decoders behind it. The first input
// byte chooses how the rest is fed (one push, or pieces of 1 to 16 bytes) and whether the harness first
// repairs the CRC of every candidate frame of a known message, so that payloads of any content reach the
// decoders (random bytes almost never carry a good CRC). Every frame is viewed, printed and decoded into
// each typed message. The parser must never throw, and its counters must add up.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "common.hpp"
#include "netpen/mavlink/codec.hpp"
#include "netpen/mavlink/crc.hpp"
#include "netpen/mavlink/messages.hpp"
#include "netpen/mavlink/parser.hpp"

namespace mav = netpen::mavlink;

namespace {

// Writes a correct CRC into every complete candidate frame (v1 or v2) of a message netpen knows.
void repair_crcs(std::vector<std::uint8_t>& b) {
  for (std::size_t i = 0; i < b.size(); ++i) {
    const bool v2 = b[i] == 0xFD;
    if (!v2 && b[i] != 0xFE) continue;
    const std::size_t header = v2 ? mav::kHeaderBytesV2 : mav::kHeaderBytesV1;
    if (i + header > b.size()) break;
    const std::size_t len = b[i + 1];
    const std::uint32_t msgid = v2 ? (std::uint32_t{b[i + 7]} | std::uint32_t{b[i + 8]} << 8 | std::uint32_t{b[i + 9]} << 16)
                                   : b[i + 5];
    const mav::MessageDef* def = mav::find_message(msgid);
    if (def == nullptr || i + header + len + mav::kCrcBytes > b.size()) continue;
    std::uint16_t crc = mav::crc_accumulate(std::span<const std::uint8_t>(b.data() + i + 1, header - 1 + len), mav::kCrcInit);
    crc = mav::crc_accumulate(def->crc_extra, crc);
    b[i + header + len] = static_cast<std::uint8_t>(crc & 0xFF);
    b[i + header + len + 1] = static_cast<std::uint8_t>(crc >> 8);
  }
}

void on_frame(const mav::Frame& f) {
  if (f.def == nullptr || f.def->id != f.msgid) netpen::fuzz::finding("frame without its definition", "");
  if (f.payload_length > mav::kMaxPayloadBytes) netpen::fuzz::finding("payload longer than 255", "");
  const mav::MessageView v = mav::view(f);
  (void)mav::to_string(v);
  int decoded = 0;
  mav::for_each_message_type([&]<class Msg>() {
    Msg m{};
    decoded += mav::decode(f, m) ? 1 : 0;
  });
  if (decoded != 1) netpen::fuzz::finding("a frame decoded into other than one typed message", "");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  std::vector<std::uint8_t> bytes(data + 1, data + size);
  if (mode & 0x80) repair_crcs(bytes);
  mav::Parser parser;
  const std::size_t piece = (mode & 0x0F) == 0 ? bytes.size() : (mode & 0x0F);
  for (std::size_t i = 0; i < bytes.size(); i += piece) {
    const std::size_t n = std::min(piece, bytes.size() - i);
    parser.push(std::span<const std::uint8_t>(bytes.data() + i, n), on_frame);
    if (parser.pending_bytes() > mav::kMaxFrameBytes) netpen::fuzz::finding("parser holds more than a frame", "");
  }
  parser.finish(on_frame);
  const mav::ParserStats& s = parser.stats();
  (void)mav::to_string(s);
  if (s.bytes != bytes.size()) netpen::fuzz::finding("bytes counted wrong", "");
  if (parser.pending_bytes() != 0) netpen::fuzz::finding("finish() left bytes", "");
  return 0;
}
