#include "netpen/bag/ros1_bag_reader.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>

#include "netpen/bag/decompress.hpp"

namespace netpen::bag {

namespace {

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
constexpr std::uint8_t kOpMessage = 0x02, kOpBagHeader = 0x03, kOpIndexData = 0x04, kOpChunk = 0x05,
                       kOpChunkInfo = 0x06, kOpConnection = 0x07;

std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 | std::uint32_t{p[3]} << 24;
}
std::int64_t time_ns(const std::uint8_t* p) { return std::int64_t{le32(p)} * 1'000'000'000 + le32(p + 4); }

using Fields = std::map<std::string, std::string>;

// "name=value" fields, each uint32 length + bytes.
bool parse_fields(std::span<const std::uint8_t> b, Fields& out, std::string& error) {
  std::size_t pos = 0;
  while (pos < b.size()) {
    if (b.size() - pos < 4) {
      error = "header field length truncated";
      return false;
    }
    const std::uint32_t n = le32(b.data() + pos);
    pos += 4;
    if (n > b.size() - pos) {
      error = "header field of " + std::to_string(n) + " bytes runs past its header";
      return false;
    }
    const std::string_view f(reinterpret_cast<const char*>(b.data() + pos), n);
    pos += n;
    const auto eq = f.find('=');
    if (eq == std::string_view::npos) {
      error = "header field without '='";
      return false;
    }
    out[std::string(f.substr(0, eq))] = std::string(f.substr(eq + 1));
  }
  return true;
}

struct Record {
  Fields header;
  std::span<const std::uint8_t> data;
  std::uint64_t end = 0;  // position after the record
  std::uint8_t op = 0;
};

// The record at `pos` of `b`, which must end by `limit`.
bool parse_record(std::span<const std::uint8_t> b, std::uint64_t pos, std::uint64_t limit, Record& r, std::string& error) {
  if (limit > b.size()) limit = b.size();
  r = {};
  if (pos + 4 > limit) {
    error = "truncated record: its header length needs 4 bytes, " + std::to_string(limit - pos) + " left";
    return false;
  }
  const std::uint32_t hlen = le32(b.data() + pos);
  if (hlen > limit - pos - 4) {
    error = "truncated record: header of " + std::to_string(hlen) + " bytes, " + std::to_string(limit - pos - 4) + " left";
    return false;
  }
  if (!parse_fields(b.subspan(pos + 4, hlen), r.header, error)) return false;
  const std::uint64_t dpos = pos + 4 + hlen;
  if (dpos + 4 > limit) {
    error = "truncated record: its data length needs 4 bytes, " + std::to_string(limit - dpos) + " left";
    return false;
  }
  const std::uint32_t dlen = le32(b.data() + dpos);
  if (dlen > limit - dpos - 4) {
    error = "truncated record: data of " + std::to_string(dlen) + " bytes, " + std::to_string(limit - dpos - 4) + " left";
    return false;
  }
  r.data = b.subspan(dpos + 4, dlen);
  r.end = dpos + 4 + dlen;
  const auto op = r.header.find("op");
  if (op == r.header.end() || op->second.size() != 1) {
    error = "record without a one-byte op field";
    return false;
  }
  r.op = static_cast<std::uint8_t>(op->second[0]);
  return true;
}

// A fixed-size integer field.
template <class T>
bool field(const Fields& h, const char* name, T& v, std::string& error) {
  const auto it = h.find(name);
  if (it == h.end() || it->second.size() != sizeof(T)) {
    error = std::string(it == h.end() ? "missing" : "malformed") + " header field '" + name + "'";
    return false;
  }
  std::memcpy(&v, it->second.data(), sizeof v);
  return true;
}
bool string_field(const Fields& h, const char* name, std::string& v, std::string& error) {
  const auto it = h.find(name);
  if (it == h.end()) {
    error = std::string("missing header field '") + name + "'";
    return false;
  }
  v = it->second;
  return true;
}

}  // namespace

Ros1BagReader::Ros1BagReader(std::vector<std::uint8_t> bytes, std::string name, const Ros1ReadOptions& options)
    : bytes_(std::move(bytes)), name_(std::move(name)), options_(options) {}

Ros1BagReader Ros1BagReader::open(const std::filesystem::path& path, const Ros1ReadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BagError(path.string() + ": offset 0: cannot open the file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw BagError(path.string() + ": offset 0: read error");
  return from_bytes(std::move(bytes), path.string(), options);
}

Ros1BagReader Ros1BagReader::from_bytes(std::vector<std::uint8_t> bytes, std::string name, const Ros1ReadOptions& options) {
  Ros1BagReader r(std::move(bytes), std::move(name), options);
  r.load();
  return r;
}

void Ros1BagReader::problem(std::uint64_t offset, const std::string& what) {
  problems_.push_back(name_ + ": offset " + std::to_string(offset) + ": " + what);
}

void Ros1BagReader::load() {
  const std::span<const std::uint8_t> b(bytes_);
  if (b.size() < kMagic.size() || std::memcmp(b.data(), kMagic.data(), kMagic.size()) != 0) {
    const std::string head(reinterpret_cast<const char*>(b.data()), std::min<std::size_t>(b.size(), 12));
    if (head.rfind("#ROSBAG V", 0) == 0)
      throw BagError(name_ + ": offset 0: ROS bag version '" + head.substr(9) + "' is not supported (only 2.0)");
    throw BagError(name_ + ": offset 0: not a ROS 1 bag (no \"#ROSBAG V2.0\" line)");
  }
  Record hdr;
  std::string error;
  const std::uint64_t hpos = kMagic.size();
  if (!parse_record(b, hpos, b.size(), hdr, error)) throw BagError(name_ + ": offset " + std::to_string(hpos) + ": bag header: " + error);
  if (hdr.op != kOpBagHeader) throw BagError(name_ + ": offset " + std::to_string(hpos) + ": the first record is not the bag header (op " + std::to_string(hdr.op) + ")");
  std::uint64_t index_pos = 0;
  std::uint32_t conn_count = 0, chunk_count = 0;
  if (!field(hdr.header, "index_pos", index_pos, error) || !field(hdr.header, "conn_count", conn_count, error) ||
      !field(hdr.header, "chunk_count", chunk_count, error))
    throw BagError(name_ + ": offset " + std::to_string(hpos) + ": bag header: " + error);

  std::uint64_t scan_end = b.size();
  if (index_pos == 0) {
    problem(hpos, "index_pos is 0: the bag was never closed (no index); reading it by a linear scan of its chunks");
  } else if (index_pos < hdr.end || index_pos >= b.size()) {
    problem(hpos, "index_pos " + std::to_string(index_pos) + " is outside the file (" + std::to_string(b.size()) +
                      " bytes; truncated?); reading it by a linear scan of its chunks");
  } else if (load_from_index(index_pos, conn_count, chunk_count, error)) {
    used_index_ = true;
  } else {
    problem(index_pos, "index unusable: " + error + "; reading the bag by a linear scan of its chunks");
    scan_end = index_pos;  // the index section is not data
  }
  if (!used_index_) {
    connections_.clear();
    chunks_.clear();
    messages_.clear();
    linear_scan(hdr.end, scan_end);
  }
  compression_.clear();
  for (const Chunk& c : chunks_) {
    auto& s = compression_[c.compression];
    ++s.chunks;
    s.compressed_bytes += c.data_size;
    s.uncompressed_bytes += c.size;
  }
  std::stable_sort(messages_.begin(), messages_.end(), [](const Ref& a, const Ref& x) { return a.time_ns < x.time_ns; });
}

bool Ros1BagReader::add_connection(const Fields& header, std::span<const std::uint8_t> data, std::string& error) {
  Ros1Connection c;
  if (!field(header, "conn", c.id, error) || !string_field(header, "topic", c.topic, error)) return false;
  Fields d;
  if (!parse_fields(data, d, error)) return false;
  if (!string_field(d, "type", c.type, error) || !string_field(d, "md5sum", c.md5sum, error)) return false;
  string_field(d, "message_definition", c.message_definition, error);
  string_field(d, "callerid", c.callerid, error);
  if (const auto it = d.find("latching"); it != d.end()) c.latching = it->second == "1";
  error.clear();
  const auto [it, inserted] = connections_.emplace(c.id, c);
  if (!inserted && (it->second.topic != c.topic || it->second.type != c.type || it->second.md5sum != c.md5sum)) {
    error = "connection " + std::to_string(c.id) + " redefined (topic " + c.topic + ", was " + it->second.topic + ")";
    return false;
  }
  return true;
}

bool Ros1BagReader::load_from_index(std::uint64_t index_pos, std::uint32_t conn_count, std::uint32_t chunk_count,
                                    std::string& why) {
  const std::span<const std::uint8_t> b(bytes_);
  std::uint64_t pos = index_pos;
  Record r;
  std::string error;
  auto fail = [&why](std::uint64_t at, const std::string& what) {
    why = "offset " + std::to_string(at) + ": " + what;
    return false;
  };
  for (std::uint32_t i = 0; i < conn_count; ++i) {
    if (!parse_record(b, pos, b.size(), r, error)) return fail(pos, "connection record: " + error);
    if (r.op != kOpConnection) return fail(pos, "expected connection record " + std::to_string(i) + ", found op " + std::to_string(r.op));
    if (!add_connection(r.header, r.data, error)) return fail(pos, error);
    pos = r.end;
  }
  struct Info {
    std::uint64_t chunk_pos;
    std::map<std::uint32_t, std::uint32_t> counts;
  };
  std::vector<Info> infos;
  for (std::uint32_t i = 0; i < chunk_count; ++i) {
    if (!parse_record(b, pos, b.size(), r, error)) return fail(pos, "chunk info record: " + error);
    if (r.op != kOpChunkInfo) return fail(pos, "expected chunk info record " + std::to_string(i) + ", found op " + std::to_string(r.op));
    std::uint32_t ver = 0, count = 0;
    Info info{};
    if (!field(r.header, "ver", ver, error) || !field(r.header, "chunk_pos", info.chunk_pos, error) ||
        !field(r.header, "count", count, error))
      return fail(pos, "chunk info: " + error);
    if (ver != 1) return fail(pos, "chunk info version " + std::to_string(ver) + " (only 1 is known)");
    if (r.data.size() != std::uint64_t{count} * 8) return fail(pos, "chunk info: data is not " + std::to_string(count) + " (conn, count) pairs");
    for (std::uint32_t k = 0; k < count; ++k) info.counts[le32(r.data.data() + 8 * k)] = le32(r.data.data() + 8 * k + 4);
    infos.push_back(std::move(info));
    pos = r.end;
  }
  for (const Info& info : infos) {
    const std::uint64_t cpos = info.chunk_pos;
    if (!parse_record(b, cpos, index_pos, r, error)) return fail(cpos, "chunk record: " + error);
    if (r.op != kOpChunk) return fail(cpos, "chunk info points at a record that is not a chunk (op " + std::to_string(r.op) + ")");
    Chunk c;
    c.offset = cpos;
    if (!string_field(r.header, "compression", c.compression, error) || !field(r.header, "size", c.size, error))
      return fail(cpos, "chunk: " + error);
    c.data_offset = static_cast<std::uint64_t>(r.data.data() - b.data());
    c.data_size = r.data.size();
    const auto chunk_index = static_cast<std::uint32_t>(chunks_.size());
    chunks_.push_back(c);
    // The chunk's index data records follow it.
    std::map<std::uint32_t, std::uint32_t> found;
    std::uint64_t ipos = r.end;
    while (ipos < index_pos) {
      Record ir;
      if (!parse_record(b, ipos, index_pos, ir, error)) return fail(ipos, "index data record: " + error);
      if (ir.op != kOpIndexData) break;
      std::uint32_t ver = 0, conn = 0, count = 0;
      if (!field(ir.header, "ver", ver, error) || !field(ir.header, "conn", conn, error) ||
          !field(ir.header, "count", count, error))
        return fail(ipos, "index data: " + error);
      if (ver != 1) return fail(ipos, "index data version " + std::to_string(ver) + " (only 1 is known)");
      if (ir.data.size() != std::uint64_t{count} * 12) return fail(ipos, "index data: data is not " + std::to_string(count) + " entries");
      if (!connections_.count(conn)) return fail(ipos, "index data for connection " + std::to_string(conn) + ", which the index does not define");
      for (std::uint32_t k = 0; k < count; ++k) {
        const std::uint8_t* e = ir.data.data() + 12 * k;
        const std::uint32_t off = le32(e + 8);
        if (off >= c.size) return fail(ipos, "index entry " + std::to_string(k) + " points past the chunk's " + std::to_string(c.size) + " bytes");
        messages_.push_back({conn, time_ns(e), chunk_index, off});
      }
      found[conn] += count;
      ipos = ir.end;
    }
    if (found != info.counts) return fail(cpos, "the chunk's index data and its chunk info disagree on the message counts");
  }
  return true;
}

void Ros1BagReader::linear_scan(std::uint64_t start, std::uint64_t end) {
  const std::span<const std::uint8_t> b(bytes_);
  std::uint64_t pos = start;
  std::string error;
  std::vector<std::uint8_t> data;
  while (pos < end) {
    Record r;
    if (!parse_record(b, pos, end, r, error)) {
      problem(pos, error + " (the file ends at " + std::to_string(b.size()) + "; " + std::to_string(chunks_.size()) +
                       " complete chunk(s) before it were read)");
      return;
    }
    if (r.op == kOpChunk) {
      Chunk c;
      c.offset = pos;
      if (!string_field(r.header, "compression", c.compression, error) || !field(r.header, "size", c.size, error)) {
        problem(pos, "chunk: " + error + "; skipped");
        ++corrupt_chunks_;
      } else {
        c.data_offset = static_cast<std::uint64_t>(r.data.data() - b.data());
        c.data_size = r.data.size();
        const auto index = static_cast<std::uint32_t>(chunks_.size());
        chunks_.push_back(c);
        const std::size_t before = messages_.size();
        if (!chunk_data(index, data, error) || !scan_chunk(index, data, error)) {
          problem(pos, "chunk: " + error + "; skipped");
          ++corrupt_chunks_;
          chunks_.back().bad = true;
          messages_.resize(before);
        }
      }
    } else if (r.op == kOpConnection) {
      if (!add_connection(r.header, r.data, error)) problem(pos, "connection: " + error);
    } else if (r.op != kOpIndexData && r.op != kOpChunkInfo) {
      problem(pos, "unexpected record (op " + std::to_string(r.op) + ") outside a chunk; skipped");
    }
    pos = r.end;
  }
}

bool Ros1BagReader::chunk_data(std::uint32_t index, std::vector<std::uint8_t>& out, std::string& error) {
  const Chunk& c = chunks_[index];
  const std::span<const std::uint8_t> in(bytes_.data() + c.data_offset, c.data_size);
  if (c.size > options_.max_chunk_bytes) {
    error = "states " + std::to_string(c.size) + " uncompressed bytes, above the limit of " + std::to_string(options_.max_chunk_bytes);
    return false;
  }
  if (c.compression == "none") {
    if (c.size != c.data_size) {
      error = "uncompressed chunk of " + std::to_string(c.data_size) + " bytes states size " + std::to_string(c.size);
      return false;
    }
    out.assign(in.begin(), in.end());
    return true;
  }
  if (c.compression == "bz2") return decompress_bz2(in, c.size, out, error);
  if (c.compression == "lz4") return decompress_lz4_frame(in, c.size, out, error);
  error = "unknown compression '" + c.compression + "' (known: none, bz2, lz4)";
  return false;
}

bool Ros1BagReader::scan_chunk(std::uint32_t index, const std::vector<std::uint8_t>& data, std::string& error) {
  const std::span<const std::uint8_t> b(data);
  std::uint64_t pos = 0;
  while (pos < b.size()) {
    Record r;
    if (!parse_record(b, pos, b.size(), r, error)) {
      error = "byte " + std::to_string(pos) + " of its uncompressed data: " + error;
      return false;
    }
    if (r.op == kOpConnection) {
      if (!add_connection(r.header, r.data, error)) return false;
    } else if (r.op == kOpMessage) {
      std::uint32_t conn = 0;
      std::uint64_t t = 0;
      if (!field(r.header, "conn", conn, error) || !field(r.header, "time", t, error)) {
        error = "byte " + std::to_string(pos) + " of its uncompressed data: message: " + error;
        return false;
      }
      const auto it = r.header.find("time");
      messages_.push_back({conn, time_ns(reinterpret_cast<const std::uint8_t*>(it->second.data())), index,
                           static_cast<std::uint32_t>(pos)});
    } else {
      error = "byte " + std::to_string(pos) + " of its uncompressed data: unexpected record (op " + std::to_string(r.op) + ")";
      return false;
    }
    pos = r.end;
  }
  return true;
}

std::map<std::uint32_t, Ros1BagReader::ConnectionStats> Ros1BagReader::connection_stats() const {
  std::map<std::uint32_t, ConnectionStats> s;
  for (const Ref& m : messages_) {  // in time order
    auto& c = s[m.conn];
    if (c.count++ == 0) c.first_ns = m.time_ns;
    c.last_ns = m.time_ns;
  }
  return s;
}

void Ros1BagReader::read_messages(const std::set<std::uint32_t>& ids, const Visitor& visit) {
  // A small cache of decompressed chunks: messages in time order mostly come from one or two chunks.
  constexpr std::size_t kCache = 4;
  struct Slot {
    std::uint32_t chunk = 0;
    std::vector<std::uint8_t> data;
    std::uint64_t used = 0;
  };
  std::vector<Slot> cache;
  cache.reserve(kCache);
  std::uint64_t tick = 0;
  std::string error;
  for (const Ref& m : messages_) {
    if (!ids.empty() && !ids.count(m.conn)) continue;
    Chunk& c = chunks_[m.chunk];
    if (c.bad) continue;
    Slot* slot = nullptr;
    for (Slot& s : cache)
      if (s.chunk == m.chunk) slot = &s;
    if (!slot) {
      if (cache.size() < kCache) cache.emplace_back();
      slot = &*std::min_element(cache.begin(), cache.end(), [](const Slot& a, const Slot& x) { return a.used < x.used; });
      slot->chunk = m.chunk;
      if (!chunk_data(m.chunk, slot->data, error)) {
        problem(c.offset, "chunk: " + error + "; its messages skipped");
        ++corrupt_chunks_;
        c.bad = true;
        slot->used = 0;
        slot->chunk = static_cast<std::uint32_t>(-1);
        continue;
      }
    }
    slot->used = ++tick;
    Record r;
    if (!parse_record(slot->data, m.offset, slot->data.size(), r, error) || r.op != kOpMessage) {
      problem(c.offset, "byte " + std::to_string(m.offset) + " of the chunk's data: the index points at " +
                            (error.empty() ? "a record that is not a message" : error) + "; message skipped");
      error.clear();
      continue;
    }
    std::uint32_t conn = 0;
    if (!field(r.header, "conn", conn, error) || conn != m.conn) {
      problem(c.offset, "byte " + std::to_string(m.offset) + " of the chunk's data: message of connection " +
                            std::to_string(conn) + " where the index says " + std::to_string(m.conn) + "; skipped");
      error.clear();
      continue;
    }
    const auto it = connections_.find(m.conn);
    if (it == connections_.end()) {
      problem(c.offset, "message of connection " + std::to_string(m.conn) + ", which the bag never defines; skipped");
      continue;
    }
    visit(Ros1Message{&it->second, m.time_ns, r.data, c.offset});
  }
}

}  // namespace netpen::bag
