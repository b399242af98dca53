#pragma once
// McapWriter: writes an MCAP file (specification format "0") as messages arrive.
//   magic, Header, [Chunk (Schema, Channel, Message records), MessageIndex per channel]..., DataEnd,
//   summary: Schema..., Channel..., Statistics, ChunkIndex..., SummaryOffset..., Footer, magic.
// Chunks hold about `chunk_size_bytes` of uncompressed records, zstd-compressed or stored; every CRC
// the format has is filled in (chunk uncompressed CRC, data section CRC, summary CRC). By default the
// file appears atomically at close(): until then it is a hidden temporary in the same folder, and a
// writer destroyed without close() leaves the target untouched. With options.in_place (a run's log) the
// target is written directly and flushed to the OS after every chunk: a writer killed mid-run (SIGKILL)
// leaves a file without summary that McapReader's lenient mode reads up to its last complete chunk.
//
// Steady state allocates nothing per message: records go into buffers that keep their capacity.
// Not thread-safe; one writer per file.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "netpen/mcap/records.hpp"

namespace netpen::io {
class AtomicOutputFile;
}

namespace netpen::mcap {

class ZstdCompressor;
class Lz4Compressor;

enum class Compression { kNone, kZstd, kLz4 };
// "none", "zstd", "lz4"; parse_compression throws std::invalid_argument for another name.
const char* to_string(Compression c);
Compression parse_compression(std::string_view name);

struct WriterOptions {
  std::string profile = "ros2";     // the Header's profile ("ros2": ROS 2 message conventions)
  std::string library = "netpen";   // the Header's library
  Compression compression = Compression::kZstd;
  int zstd_level = 1;               // 1 is fast enough to run inside the simulator loop
  std::size_t chunk_size_bytes = std::size_t{1} << 20;  // close a chunk once its records reach this
  bool in_place = false;            // write the target directly, flushed per chunk (see above)
};

class McapWriter {
 public:
  // Opens the temporary file and writes magic and Header; throws McapError naming the path.
  McapWriter(std::filesystem::path path, WriterOptions options = {});
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Registers a schema / channel and returns its id (1, 2, ...). A channel's schema_id must come from
  // add_schema (or be 0 for schemaless data). Both records are written before any message that uses them.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                            const std::vector<std::pair<std::string, std::string>>& metadata = {});

  // Appends one message; `sequence` is the channel's own counter (0, 1, ...). Throws std::invalid_argument
  // for an unknown channel and McapError on a write error.
  void write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             std::span<const std::uint8_t> data);

  // Writes the last chunk, DataEnd, the summary and the footer, and renames the file into place.
  // Throws McapError on failure (the target is then untouched). Nothing may be written after close().
  void close();

  // Counts so far (the Statistics record close() writes).
  const Statistics& statistics() const { return stats_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct ChannelState {
    bool known = false;
    std::uint32_t next_sequence = 0;
    std::vector<std::uint64_t> index;  // this chunk's (log_time, offset) pairs, flattened
  };
  void out(const void* p, std::size_t n);  // to the file, through the data section CRC
  void flush_chunk();
  void require_open() const;

  std::filesystem::path path_;
  WriterOptions options_;
  std::unique_ptr<io::AtomicOutputFile> file_;
  std::unique_ptr<ZstdCompressor> zstd_;
  std::unique_ptr<Lz4Compressor> lz4_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  bool closed_ = false;

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<ChannelState> channel_state_;     // by channel id
  std::vector<std::uint16_t> chunk_channels_;   // channels with messages in the open chunk, in first-use order
  std::vector<std::uint8_t> chunk_;             // the open chunk's uncompressed records
  std::uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0;
  bool chunk_has_messages_ = false;
  std::vector<std::uint8_t> scratch_;           // record prefixes and message indexes
  std::vector<ChunkIndex> chunk_indexes_;
  Statistics stats_;
};

}  // namespace netpen::mcap
