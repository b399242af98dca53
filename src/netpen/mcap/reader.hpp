#pragma once
// McapReader: reads an MCAP file (specification format "0"), netpen's or any other tool's.
//
// open() reads the file into memory (memory = file size), checks magic, Header and Footer, scans the
// data section record by record (verifying the data section CRC at DataEnd) and reads the summary
// (Schema, Channel, Statistics, ChunkIndex; verifying the summary CRC). Messages are decoded on demand,
// chunk by chunk (verifying each chunk's uncompressed CRC); chunks may be stored or zstd-compressed.
//
// Errors read "FILE: offset N: what is wrong", N a byte offset in the file. With options.strict (the
// default) the first problem throws McapError. Otherwise problems() collects them and the reader goes on
// with what it can read: a truncated file, or one never closed, is read by scanning its records
// sequentially up to the damage; a bad chunk is skipped. Magic or Header unreadable: always throws.
// Nothing in the file can make the reader allocate much more than the file size, except a chunk whose
// compressed data really expands (bounded by options.max_chunk_bytes).
//
// Opcodes 0x80-0xFF (application records) are skipped; 0x00 and 0x10-0x7F, which format "0" does not
// define, are problems (a damaged file, or a newer format than this reader knows).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "netpen/mcap/records.hpp"

namespace netpen::mcap {

struct ReadOptions {
  bool strict = true;
  bool verify_crcs = true;
  std::uint64_t max_chunk_bytes = std::uint64_t{1} << 32;  // uncompressed size above this is a problem
};

class McapReader {
 public:
  using Visitor = std::function<void(const MessageView&)>;

  static McapReader open(const std::filesystem::path& path, const ReadOptions& options = {});
  // The same for bytes already in memory; `name` stands for the file name in errors.
  static McapReader from_bytes(std::vector<std::uint8_t> bytes, std::string name, const ReadOptions& options = {});

  const std::string& profile() const { return profile_; }
  const std::string& library() const { return library_; }
  const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  // The file's own Statistics record, if its summary has one.
  const std::optional<Statistics>& statistics() const { return statistics_; }
  // The summary's chunk indexes, in file order; empty without a summary.
  const std::vector<ChunkIndex>& chunk_indexes() const { return chunk_indexes_; }
  bool has_summary() const { return has_summary_; }
  std::uint64_t chunk_count() const;  // chunks found in the data section
  // Problems found so far (lenient mode only; in strict mode the first one was thrown).
  const std::vector<std::string>& problems() const { return problems_; }

  // Every message in file order.
  void read_messages(const Visitor& visit);
  // Every message in log_time order (ties in file order), through the chunk and message indexes, which
  // are checked against the records they point at. Without indexes: reads in file order and sorts
  // (holding all messages in memory).
  void read_messages_by_time(const Visitor& visit);

  // Cross-checks the summary against the data: Statistics against the messages present, each ChunkIndex
  // against its chunk, each MessageIndex against the chunk's messages. Returns what disagrees (empty:
  // consistent), each as "FILE: offset N: ...". Never throws for the file's content.
  std::vector<std::string> check_summary();

 private:
  struct Item {  // a Chunk or a Message record in the data section
    bool is_chunk = false;
    std::uint64_t offset = 0;  // of the record's opcode
    std::uint64_t length = 0;  // of the whole record
    std::uint64_t start_time = 0, end_time = 0, uncompressed_size = 0;
    std::uint32_t uncompressed_crc = 0;
    std::string compression;
    std::uint64_t records_offset = 0, records_size = 0;  // compressed records within the file
  };
  using RawVisitor = std::function<void(std::size_t item, std::uint64_t offset_in_chunk, const MessageView&)>;

  McapReader(std::vector<std::uint8_t> bytes, std::string name, const ReadOptions& options);
  void problem(std::uint64_t offset, const std::string& what);
  void scan();
  void scan_data(std::uint64_t end);
  void read_summary(std::uint64_t start, std::uint64_t end);
  void add_schema(const Schema& s, std::uint64_t offset);
  void add_channel(const Channel& c, std::uint64_t offset);
  // Decompressed records of chunk `item`, verified; nullptr after a problem (lenient mode).
  const std::vector<std::uint8_t>* chunk_records(std::size_t item, std::vector<std::uint8_t>& buffer);
  void pass(const RawVisitor& visit);

  std::vector<std::uint8_t> bytes_;
  std::string name_;
  ReadOptions options_;
  std::string profile_, library_;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::optional<Statistics> statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
  bool has_summary_ = false;
  std::vector<Item> items_;
  std::vector<std::string> problems_;
};

}  // namespace netpen::mcap
