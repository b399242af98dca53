#pragma once
// MCAP records as netpen's writer and reader use them (MCAP specification, format version "0").
// A file is: magic, Header, data records (Schema, Channel, Message, Chunk, MessageIndex, Attachment,
// Metadata), DataEnd, the optional summary section (Schema, Channel, Statistics, ChunkIndex, ...,
// SummaryOffset), Footer, magic. Every record is opcode (uint8), content length (uint64), content; all
// integers little-endian; a string is uint32 length + bytes; a map is uint32 byte length + entries.
// Times are nanoseconds (log_time: when it was recorded; publish_time: when it was sent).
#include <array>
#include <cstdint>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace netpen::mcap {

inline constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Record header: opcode + content length.
inline constexpr std::size_t kRecordPrefixBytes = 9;
// Message content before its data: channel_id u16, sequence u32, log_time u64, publish_time u64.
inline constexpr std::size_t kMessagePrefixBytes = 22;

// What a malformed or unreadable file raises. what() is "FILE: offset N: what is wrong".
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Schema {
  std::uint16_t id = 0;  // 1..65535; 0 means "no schema"
  std::string name;      // e.g. "nav_msgs/msg/Odometry"
  std::string encoding;  // e.g. "ros2msg"
  std::string data;      // the schema text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  // e.g. "cdr"
  std::vector<std::pair<std::string, std::string>> metadata;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;  // ns; 0 with no messages
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;  // file offset of the Chunk record (its opcode)
  std::uint64_t chunk_length = 0;        // the whole record, prefix included
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;  // channel -> MessageIndex record offset
  std::uint64_t message_index_length = 0;  // bytes of the MessageIndex records after the chunk
  std::string compression;                 // "", "zstd" or "lz4"
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

// One message as the reader hands it out; `data` points into the reader's buffers and is valid only
// during the visit.
struct MessageView {
  const Channel* channel = nullptr;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  std::span<const std::uint8_t> data;
};

}  // namespace netpen::mcap
