// Fuzz target: the DVL line parser (dvl::ReportParser, newline-framed JSON of the Water Linked A50) and
// the simulated DVL's command parser (dvl::parse_command). The first input byte chooses the piece size
// the rest is fed in and a small line limit (to reach the overlong-line path). The parser must never
// throw; every line is counted exactly once; what it accepts converts to a DvlSample.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <variant>

#include "common.hpp"
#include "netpen/dvl/protocol.hpp"

namespace dvl = netpen::dvl;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  const std::span<const std::uint8_t> bytes(data + 1, size - 1);
  const std::size_t max_line = (mode & 0x40) ? 64 : dvl::ReportParser::kDefaultMaxLineBytes;
  dvl::ReportParser parser(max_line);
  const std::size_t piece = (mode & 0x0F) == 0 ? bytes.size() : (mode & 0x0F) * 7;
  std::uint64_t reports = 0;
  for (std::size_t i = 0; i < bytes.size(); i += piece) {
    for (const dvl::Report& r : parser.feed(bytes.subspan(i, std::min(piece, bytes.size() - i)))) {
      ++reports;
      if (const auto* v = std::get_if<dvl::VelocityReport>(&r)) {
        (void)dvl::to_dvl_sample(*v, 1'000'000'000);
        (void)dvl::validity_stamp(*v, 1'000'000'000);
        (void)dvl::encode(*v);
      } else if (const auto* d = std::get_if<dvl::DeadReckoningReport>(&r)) {
        (void)dvl::encode(*d);
      } else {
        (void)dvl::encode(std::get<dvl::Response>(r));
      }
    }
    if (parser.pending_bytes() > max_line) netpen::fuzz::finding("parser holds more than a line", "");
  }
  const dvl::ParserStats& s = parser.stats();
  if (s.lines != s.velocity + s.dead_reckoning + s.responses + s.rejected()) {
    netpen::fuzz::finding("lines do not add up", dvl::to_string(s));
  }
  if (reports != s.velocity + s.dead_reckoning + s.responses) netpen::fuzz::finding("reports counted wrong", "");
  // The same bytes as one command line of the simulated A50.
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  (void)dvl::parse_command(text.substr(0, text.find('\n')));
  return 0;
}
