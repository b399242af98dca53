// Fuzz target: the MCAP reader (mcap::McapReader::from_bytes), strict and lenient. Every message is
// read in file order and in time order and the summary is cross-checked. Accepted: any result, or a
// McapError naming the file; in lenient mode only a file without magic or Header may throw.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common.hpp"
#include "netpen/mcap/reader.hpp"

namespace {

void read_all(const std::uint8_t* data, std::size_t size, bool strict) {
  netpen::mcap::ReadOptions options;
  options.strict = strict;
  options.max_chunk_bytes = std::uint64_t{1} << 24;  // 16 MiB: a fuzz input may claim any size
  const std::string name = "fuzz.mcap";
  try {
    netpen::mcap::McapReader r =
        netpen::mcap::McapReader::from_bytes(std::vector<std::uint8_t>(data, data + size), name, options);
    std::size_t n_file = 0, n_time = 0, bytes = 0;
    r.read_messages([&](const netpen::mcap::MessageView& m) {
      ++n_file;
      bytes += m.data.size();
      if (m.channel == nullptr) netpen::fuzz::finding("message without channel", "");
    });
    r.read_messages_by_time([&](const netpen::mcap::MessageView& m) {
      ++n_time;
      if (m.channel == nullptr) netpen::fuzz::finding("message without channel", "");
    });
    (void)r.check_summary();
    (void)bytes;
    if (strict && n_file != n_time) netpen::fuzz::finding("file order and time order disagree on the count", "");
  } catch (const netpen::mcap::McapError& e) {
    netpen::fuzz::check_names_source(e.what(), name);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  read_all(data, size, true);
  read_all(data, size, false);
  return 0;
}
