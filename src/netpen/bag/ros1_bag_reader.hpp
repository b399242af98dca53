#pragma once
// Ros1BagReader: reads a ROS 1 bag, format 2.0 (wiki.ros.org/Bags/Format/2.0), written by rosbag or
// any other tool; chunks stored ("none"), bz2 or lz4 (roslz4: the LZ4 frame format).
//
// A bag is "#ROSBAG V2.0\n", then records: uint32 header length, header fields (uint32 length +
// "name=value" each; `op` says the record type), uint32 data length, data. Records: bag header (op 3:
// index_pos, conn_count, chunk_count), chunks (op 5: compression, size) holding connection (op 7) and
// message (op 2: conn, time) records, each chunk followed by one index data record (op 4) per
// connection in it (time + offset of each message in the uncompressed chunk); at index_pos the index
// section: every connection record again, then one chunk info record (op 6) per chunk.
//
// open() reads the file into memory. With a usable index it reads only the index section, the chunk
// headers and their index data: no chunk is decompressed until its messages are read. Without one
// (index_pos 0: the recorder never closed the bag; index_pos beyond the end: truncated; or an index
// that disagrees with the records it points at) it scans the file record by record, decompressing
// each chunk, up to the first damage: "reading what can be read". A chunk that does not decompress or
// whose records are malformed is reported and skipped (corrupt_chunks() counts them).
// Messages are then visited in time order (ties in file order).
//
// Problems never throw: they are collected in problems(), each "FILE: offset N: what is wrong" (N a
// byte offset in the file). Only a file that is not a ROS 1 bag 2.0, or whose bag header record is
// unreadable, throws BagError.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace netpen::bag {

// What an unreadable bag raises. what() is "FILE: offset N: what is wrong".
class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Ros1Connection {
  std::uint32_t id = 0;
  std::string topic;
  std::string type;                // e.g. "sensor_msgs/Image"
  std::string md5sum;              // 32 hex digits
  std::string message_definition;  // the full definition text, dependencies after "MSG: " lines
  std::string callerid;
  bool latching = false;
};

struct Ros1Message {
  const Ros1Connection* connection = nullptr;
  std::int64_t time_ns = 0;  // the record's receive time
  std::span<const std::uint8_t> data;  // the serialized message; valid during the visit only
  std::uint64_t chunk_offset = 0;      // file offset of the chunk holding it (for error messages)
};

struct Ros1ReadOptions {
  std::uint64_t max_chunk_bytes = std::uint64_t{1} << 30;  // an uncompressed chunk above this is a problem
};

class Ros1BagReader {
 public:
  using Visitor = std::function<void(const Ros1Message&)>;

  static Ros1BagReader open(const std::filesystem::path& path, const Ros1ReadOptions& options = {});
  static Ros1BagReader from_bytes(std::vector<std::uint8_t> bytes, std::string name, const Ros1ReadOptions& options = {});

  const std::string& name() const { return name_; }
  const std::map<std::uint32_t, Ros1Connection>& connections() const { return connections_; }
  std::size_t message_count() const { return messages_.size(); }
  std::size_t chunk_count() const { return chunks_.size(); }
  // Chunks per compression ("none", "bz2", "lz4"), and their compressed and uncompressed bytes.
  struct CompressionStats {
    std::uint64_t chunks = 0, compressed_bytes = 0, uncompressed_bytes = 0;
  };
  const std::map<std::string, CompressionStats>& compression() const { return compression_; }
  // True when the messages were found through the bag's index; false after a linear scan.
  bool used_index() const { return used_index_; }
  std::uint64_t corrupt_chunks() const { return corrupt_chunks_; }
  const std::vector<std::string>& problems() const { return problems_; }
  // Messages of each connection (as found), and the first and last time (ns).
  struct ConnectionStats {
    std::uint64_t count = 0;
    std::int64_t first_ns = 0, last_ns = 0;
  };
  std::map<std::uint32_t, ConnectionStats> connection_stats() const;

  // Every message of the given connections (all if empty), in time order. A chunk found corrupt now
  // is reported, counted and its messages skipped.
  void read_messages(const std::set<std::uint32_t>& connection_ids, const Visitor& visit);

 private:
  struct Chunk {
    std::uint64_t offset = 0;  // of the chunk record
    std::string compression;
    std::uint32_t size = 0;    // uncompressed
    std::uint64_t data_offset = 0, data_size = 0;
    bool bad = false;
  };
  struct Ref {
    std::uint32_t conn = 0;
    std::int64_t time_ns = 0;
    std::uint32_t chunk = 0;
    std::uint32_t offset = 0;  // of the message record in the uncompressed chunk
  };

  Ros1BagReader(std::vector<std::uint8_t> bytes, std::string name, const Ros1ReadOptions& options);
  void problem(std::uint64_t offset, const std::string& what);
  void load();
  bool load_from_index(std::uint64_t index_pos, std::uint32_t conn_count, std::uint32_t chunk_count, std::string& why);
  void linear_scan(std::uint64_t start, std::uint64_t end);
  bool chunk_data(std::uint32_t chunk, std::vector<std::uint8_t>& out, std::string& error);
  bool scan_chunk(std::uint32_t chunk, const std::vector<std::uint8_t>& data, std::string& error);
  bool add_connection(const std::map<std::string, std::string>& header, std::span<const std::uint8_t> data,
                      std::string& error);

  std::vector<std::uint8_t> bytes_;
  std::string name_;
  Ros1ReadOptions options_;
  std::map<std::uint32_t, Ros1Connection> connections_;
  std::vector<Chunk> chunks_;
  std::vector<Ref> messages_;  // sorted by time, ties in file order
  std::map<std::string, CompressionStats> compression_;
  bool used_index_ = false;
  std::uint64_t corrupt_chunks_ = 0;
  std::vector<std::string> problems_;
};

}  // namespace netpen::bag
