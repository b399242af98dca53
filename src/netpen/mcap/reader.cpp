#include "netpen/mcap/reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <list>

#include "netpen/mcap/crc32.hpp"
#include "netpen/mcap/lz4.hpp"
#include "netpen/mcap/zstd.hpp"

namespace netpen::mcap {
namespace {

// Thrown by Cursor on malformed content; turned into a problem() at the record that holds it.
struct Bad {
  std::uint64_t offset;
  std::string what;
};

std::string hex2(unsigned v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02x", v & 0xFFu);
  return buf;
}

const char* opcode_name(std::uint8_t op) {
  switch (op) {
    case 0x01: return "Header";
    case 0x02: return "Footer";
    case 0x03: return "Schema";
    case 0x04: return "Channel";
    case 0x05: return "Message";
    case 0x06: return "Chunk";
    case 0x07: return "MessageIndex";
    case 0x08: return "ChunkIndex";
    case 0x09: return "Attachment";
    case 0x0A: return "AttachmentIndex";
    case 0x0B: return "Statistics";
    case 0x0C: return "Metadata";
    case 0x0D: return "MetadataIndex";
    case 0x0E: return "SummaryOffset";
    case 0x0F: return "DataEnd";
    default: return nullptr;
  }
}

std::string record_name(std::uint8_t op) {
  const char* n = opcode_name(op);
  return n ? std::string(n) : "record " + hex2(op);
}

bool is_application_opcode(std::uint8_t op) { return op >= 0x80; }

// Bounds-checked little-endian reads over [pos, end) of a buffer; `base` is the file offset of byte 0
// (for error offsets).
class Cursor {
 public:
  Cursor(const std::uint8_t* data, std::uint64_t pos, std::uint64_t end, std::uint64_t base = 0)
      : data_(data), pos_(pos), end_(end), base_(base) {}
  std::uint64_t pos() const { return pos_; }
  std::uint64_t left() const { return end_ - pos_; }
  void need(std::uint64_t n, const char* what) const {
    if (n > left())
      throw Bad{base_ + pos_, std::string(what) + " needs " + std::to_string(n) + " bytes, the record has " +
                                  std::to_string(left()) + " left"};
  }
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, data_ + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::string string(const char* what) {
    const auto n = get<std::uint32_t>(what);
    need(n, what);
    std::string s(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return s;
  }
  // A map's uint32 byte length; returns a cursor over exactly its entries.
  Cursor map(const char* what) {
    const auto n = get<std::uint32_t>(what);
    need(n, what);
    Cursor c(data_, pos_, pos_ + n, base_);
    pos_ += n;
    return c;
  }
  bool done() const { return pos_ == end_; }

 private:
  const std::uint8_t* data_;
  std::uint64_t pos_, end_, base_;
};

Schema parse_schema(Cursor c) {
  Schema s;
  s.id = c.get<std::uint16_t>("Schema id");
  s.name = c.string("Schema name");
  s.encoding = c.string("Schema encoding");
  s.data = c.string("Schema data");
  return s;
}

Channel parse_channel(Cursor c) {
  Channel ch;
  ch.id = c.get<std::uint16_t>("Channel id");
  ch.schema_id = c.get<std::uint16_t>("Channel schema_id");
  ch.topic = c.string("Channel topic");
  ch.message_encoding = c.string("Channel message_encoding");
  Cursor m = c.map("Channel metadata");
  while (!m.done()) {
    std::string k = m.string("Channel metadata key");
    std::string v = m.string("Channel metadata value");
    ch.metadata.emplace_back(std::move(k), std::move(v));
  }
  return ch;
}

struct MessageHead {
  std::uint16_t channel_id;
  std::uint32_t sequence;
  std::uint64_t log_time, publish_time;
};

MessageHead parse_message_head(Cursor& c) {
  MessageHead h;
  h.channel_id = c.get<std::uint16_t>("Message channel_id");
  h.sequence = c.get<std::uint32_t>("Message sequence");
  h.log_time = c.get<std::uint64_t>("Message log_time");
  h.publish_time = c.get<std::uint64_t>("Message publish_time");
  return h;
}

}  // namespace

McapReader McapReader::open(const std::filesystem::path& path, const ReadOptions& options) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw McapError(path.string() + ": cannot open: " + std::strerror(errno));
  std::vector<std::uint8_t> bytes;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec) bytes.resize(static_cast<std::size_t>(size));
  const std::size_t got = bytes.empty() ? 0 : std::fread(bytes.data(), 1, bytes.size(), f);
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (ec || bad || got != bytes.size()) throw McapError(path.string() + ": read error");
  return McapReader(std::move(bytes), path.string(), options);
}

McapReader McapReader::from_bytes(std::vector<std::uint8_t> bytes, std::string name, const ReadOptions& options) {
  return McapReader(std::move(bytes), std::move(name), options);
}

McapReader::McapReader(std::vector<std::uint8_t> bytes, std::string name, const ReadOptions& options)
    : bytes_(std::move(bytes)), name_(std::move(name)), options_(options) {
  scan();
}

void McapReader::problem(std::uint64_t offset, const std::string& what) {
  std::string s = name_ + ": offset " + std::to_string(offset) + ": " + what;
  if (options_.strict) throw McapError(s);
  problems_.push_back(std::move(s));
}

std::uint64_t McapReader::chunk_count() const {
  return static_cast<std::uint64_t>(std::count_if(items_.begin(), items_.end(), [](const Item& i) { return i.is_chunk; }));
}

void McapReader::add_schema(const Schema& s, std::uint64_t offset) {
  if (s.id == 0) return problem(offset, "Schema with id 0 (reserved for \"no schema\")");
  auto [it, inserted] = schemas_.emplace(s.id, s);
  if (!inserted && (it->second.name != s.name || it->second.encoding != s.encoding || it->second.data != s.data))
    problem(offset, "Schema " + std::to_string(s.id) + " redefined differently");
}

void McapReader::add_channel(const Channel& c, std::uint64_t offset) {
  if (c.schema_id != 0 && !schemas_.count(c.schema_id))
    return problem(offset, "Channel " + std::to_string(c.id) + " (" + c.topic + ") names unknown schema " +
                               std::to_string(c.schema_id));
  auto [it, inserted] = channels_.emplace(c.id, c);
  if (!inserted && (it->second.topic != c.topic || it->second.schema_id != c.schema_id ||
                    it->second.message_encoding != c.message_encoding))
    problem(offset, "Channel " + std::to_string(c.id) + " redefined differently");
}

void McapReader::scan() {
  const std::uint64_t size = bytes_.size();
  if (size < kMagic.size() || !std::equal(kMagic.begin(), kMagic.end(), bytes_.begin()))
    throw McapError(name_ + ": offset 0: not an MCAP file (no MCAP magic)");

  // Footer: the 29 bytes (opcode, length 20, content) before the closing magic.
  constexpr std::uint64_t kFooterBytes = kRecordPrefixBytes + 20;
  bool footer = false;
  std::uint64_t footer_at = 0, summary_start = 0, summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
  if (size >= 2 * kMagic.size() + kFooterBytes &&
      std::equal(kMagic.begin(), kMagic.end(), bytes_.end() - static_cast<std::ptrdiff_t>(kMagic.size()))) {
    footer_at = size - kMagic.size() - kFooterBytes;
    Cursor c(bytes_.data(), footer_at, size - kMagic.size());
    if (c.get<std::uint8_t>("Footer") == static_cast<std::uint8_t>(Opcode::kFooter) && c.get<std::uint64_t>("Footer") == 20) {
      footer = true;
      summary_start = c.get<std::uint64_t>("Footer");
      summary_offset_start = c.get<std::uint64_t>("Footer");
      summary_crc = c.get<std::uint32_t>("Footer");
    }
  }
  if (!footer) {
    // Always a problem; in lenient mode the data section is still read as far as it goes.
    problem(size, "no Footer and closing magic (file truncated or never closed); reading records sequentially");
  } else if (summary_start != 0 && (summary_start < kMagic.size() || summary_start > footer_at)) {
    problem(footer_at, "Footer summary_start " + std::to_string(summary_start) + " lies outside the file");
    summary_start = 0;
  }
  if (footer && summary_offset_start != 0 &&
      (summary_offset_start < summary_start || summary_offset_start > footer_at)) {
    problem(footer_at, "Footer summary_offset_start " + std::to_string(summary_offset_start) + " lies outside the summary");
    summary_offset_start = 0;
  }

  scan_data(footer ? (summary_start != 0 ? summary_start : footer_at) : size);

  if (footer && summary_start != 0) {
    if (options_.verify_crcs && summary_crc != 0) {
      const std::uint32_t crc = crc32(0, bytes_.data() + summary_start, footer_at + kRecordPrefixBytes + 16 - summary_start);
      if (crc != summary_crc)
        problem(footer_at, "summary CRC mismatch: Footer has " + std::to_string(summary_crc) + ", summary bytes give " +
                               std::to_string(crc));
    }
    read_summary(summary_start, summary_offset_start != 0 ? summary_offset_start : footer_at);
  }
  if (!has_summary_ && !items_.empty()) pass(nullptr);  // collect the Schema and Channel records inside chunks
}

void McapReader::scan_data(std::uint64_t end) {
  std::uint64_t pos = kMagic.size();
  bool first = true, data_end = false;
  while (pos < end) {
    if (end - pos < kRecordPrefixBytes) {
      problem(pos, "truncated record: " + std::to_string(end - pos) + " bytes left, a record prefix needs 9");
      return;
    }
    const std::uint8_t op = bytes_[pos];
    std::uint64_t len;
    std::memcpy(&len, bytes_.data() + pos + 1, 8);
    if (len > end - pos - kRecordPrefixBytes) {
      problem(pos, "truncated " + record_name(op) + " record: content length " + std::to_string(len) + ", " +
                       std::to_string(end - pos - kRecordPrefixBytes) + " bytes left");
      return;
    }
    const std::uint64_t content = pos + kRecordPrefixBytes;
    Cursor c(bytes_.data(), content, content + len);
    try {
      if (first && op != static_cast<std::uint8_t>(Opcode::kHeader))
        throw McapError(name_ + ": offset " + std::to_string(pos) + ": the first record is " + record_name(op) +
                        ", not Header");
      switch (static_cast<Opcode>(op)) {
        case Opcode::kHeader:
          if (!first) throw Bad{pos, "a second Header record"};
          profile_ = c.string("Header profile");
          library_ = c.string("Header library");
          break;
        case Opcode::kSchema: add_schema(parse_schema(c), pos); break;
        case Opcode::kChannel: add_channel(parse_channel(c), pos); break;
        case Opcode::kMessage: {
          Item it;
          it.offset = pos;
          it.length = kRecordPrefixBytes + len;
          parse_message_head(c);  // checks the record holds its fields
          items_.push_back(std::move(it));
          break;
        }
        case Opcode::kChunk: {
          Item it;
          it.is_chunk = true;
          it.offset = pos;
          it.length = kRecordPrefixBytes + len;
          it.start_time = c.get<std::uint64_t>("Chunk message_start_time");
          it.end_time = c.get<std::uint64_t>("Chunk message_end_time");
          it.uncompressed_size = c.get<std::uint64_t>("Chunk uncompressed_size");
          it.uncompressed_crc = c.get<std::uint32_t>("Chunk uncompressed_crc");
          it.compression = c.string("Chunk compression");
          it.records_size = c.get<std::uint64_t>("Chunk records length");
          c.need(it.records_size, "Chunk records");
          it.records_offset = c.pos();
          items_.push_back(std::move(it));
          break;
        }
        case Opcode::kDataEnd: {
          data_end = true;
          const auto crc = c.get<std::uint32_t>("DataEnd data_section_crc");
          if (options_.verify_crcs && crc != 0) {
            const std::uint32_t actual = crc32(0, bytes_.data(), pos);
            if (actual != crc)
              throw Bad{pos, "data section CRC mismatch: DataEnd has " + std::to_string(crc) + ", the data gives " +
                                 std::to_string(actual)};
          }
          break;
        }
        case Opcode::kMessageIndex:
        case Opcode::kAttachment:
        case Opcode::kMetadata:
          break;  // valid in the data section; netpen does not use them here
        case Opcode::kFooter:
          throw Bad{pos, "Footer record inside the data section"};
        case Opcode::kChunkIndex:
        case Opcode::kAttachmentIndex:
        case Opcode::kStatistics:
        case Opcode::kMetadataIndex:
        case Opcode::kSummaryOffset:
          throw Bad{pos, record_name(op) + " record in the data section (it belongs in the summary)"};
        default:
          if (!is_application_opcode(op)) throw Bad{pos, "unknown record opcode " + hex2(op)};
          break;
      }
    } catch (const Bad& b) {
      problem(b.offset, b.what);
    }
    first = false;
    pos = content + len;
    if (data_end) break;
  }
  if (!data_end) problem(pos, "no DataEnd record");
}

void McapReader::read_summary(std::uint64_t start, std::uint64_t end) {
  has_summary_ = true;
  std::uint64_t pos = start;
  while (pos < end) {
    if (end - pos < kRecordPrefixBytes) return problem(pos, "truncated summary record");
    const std::uint8_t op = bytes_[pos];
    std::uint64_t len;
    std::memcpy(&len, bytes_.data() + pos + 1, 8);
    if (len > end - pos - kRecordPrefixBytes)
      return problem(pos, "summary " + record_name(op) + " record runs past the summary (" + std::to_string(len) +
                              " bytes)");
    const std::uint64_t content = pos + kRecordPrefixBytes;
    Cursor c(bytes_.data(), content, content + len);
    try {
      switch (static_cast<Opcode>(op)) {
        case Opcode::kSchema: add_schema(parse_schema(c), pos); break;
        case Opcode::kChannel: add_channel(parse_channel(c), pos); break;
        case Opcode::kStatistics: {
          Statistics s;
          s.message_count = c.get<std::uint64_t>("Statistics message_count");
          s.schema_count = c.get<std::uint16_t>("Statistics schema_count");
          s.channel_count = c.get<std::uint32_t>("Statistics channel_count");
          s.attachment_count = c.get<std::uint32_t>("Statistics attachment_count");
          s.metadata_count = c.get<std::uint32_t>("Statistics metadata_count");
          s.chunk_count = c.get<std::uint32_t>("Statistics chunk_count");
          s.message_start_time = c.get<std::uint64_t>("Statistics message_start_time");
          s.message_end_time = c.get<std::uint64_t>("Statistics message_end_time");
          Cursor m = c.map("Statistics channel_message_counts");
          while (!m.done()) {
            const auto id = m.get<std::uint16_t>("Statistics channel id");
            s.channel_message_counts[id] = m.get<std::uint64_t>("Statistics channel count");
          }
          statistics_ = std::move(s);
          break;
        }
        case Opcode::kChunkIndex: {
          ChunkIndex ci;
          ci.message_start_time = c.get<std::uint64_t>("ChunkIndex message_start_time");
          ci.message_end_time = c.get<std::uint64_t>("ChunkIndex message_end_time");
          ci.chunk_start_offset = c.get<std::uint64_t>("ChunkIndex chunk_start_offset");
          ci.chunk_length = c.get<std::uint64_t>("ChunkIndex chunk_length");
          Cursor m = c.map("ChunkIndex message_index_offsets");
          while (!m.done()) {
            const auto id = m.get<std::uint16_t>("ChunkIndex channel id");
            ci.message_index_offsets[id] = m.get<std::uint64_t>("ChunkIndex message index offset");
          }
          ci.message_index_length = c.get<std::uint64_t>("ChunkIndex message_index_length");
          ci.compression = c.string("ChunkIndex compression");
          ci.compressed_size = c.get<std::uint64_t>("ChunkIndex compressed_size");
          ci.uncompressed_size = c.get<std::uint64_t>("ChunkIndex uncompressed_size");
          chunk_indexes_.push_back(std::move(ci));
          break;
        }
        case Opcode::kAttachmentIndex:
        case Opcode::kMetadataIndex:
        case Opcode::kSummaryOffset:
          break;
        default:
          if (!is_application_opcode(op)) throw Bad{pos, record_name(op) + " record in the summary section"};
          break;
      }
    } catch (const Bad& b) {
      problem(b.offset, b.what);
    }
    pos = content + len;
  }
}

const std::vector<std::uint8_t>* McapReader::chunk_records(std::size_t item, std::vector<std::uint8_t>& buffer) {
  const Item& it = items_[item];
  const std::uint8_t* src = bytes_.data() + it.records_offset;
  if (it.uncompressed_size > options_.max_chunk_bytes) {
    problem(it.offset, "Chunk uncompressed_size " + std::to_string(it.uncompressed_size) + " exceeds the limit of " +
                           std::to_string(options_.max_chunk_bytes) + " bytes");
    return nullptr;
  }
  if (it.compression.empty()) {
    if (it.uncompressed_size != it.records_size) {
      problem(it.offset, "uncompressed Chunk holds " + std::to_string(it.records_size) + " bytes of records, its uncompressed_size says " +
                             std::to_string(it.uncompressed_size));
      return nullptr;
    }
    buffer.assign(src, src + it.records_size);
  } else if (it.compression == "zstd") {
    const std::string err = zstd_decompress({src, static_cast<std::size_t>(it.records_size)}, it.uncompressed_size, buffer);
    if (!err.empty()) {
      problem(it.offset, "Chunk: " + err);
      return nullptr;
    }
  } else if (it.compression == "lz4") {
    const std::string err = lz4_decompress({src, static_cast<std::size_t>(it.records_size)}, it.uncompressed_size, buffer);
    if (!err.empty()) {
      problem(it.offset, "Chunk: " + err);
      return nullptr;
    }
  } else {
    problem(it.offset, "Chunk compression '" + it.compression + "' is not supported (netpen reads '', 'zstd' and 'lz4')");
    return nullptr;
  }
  if (options_.verify_crcs && it.uncompressed_crc != 0) {
    const std::uint32_t crc = crc32(0, buffer.data(), buffer.size());
    if (crc != it.uncompressed_crc) {
      problem(it.offset, "Chunk CRC mismatch: the chunk has " + std::to_string(it.uncompressed_crc) +
                             ", its records give " + std::to_string(crc));
      return nullptr;
    }
  }
  return &buffer;
}

void McapReader::pass(const RawVisitor& visit) {
  std::vector<std::uint8_t> buffer;
  for (std::size_t i = 0; i < items_.size(); ++i) {
    const Item& it = items_[i];
    if (!it.is_chunk) {
      Cursor c(bytes_.data(), it.offset + kRecordPrefixBytes, it.offset + it.length);
      const MessageHead h = parse_message_head(c);  // checked by scan_data
      const auto ch = channels_.find(h.channel_id);
      if (ch == channels_.end()) {
        problem(it.offset, "Message on unknown channel " + std::to_string(h.channel_id));
        continue;
      }
      if (visit)
        visit(i, 0, MessageView{&ch->second, h.sequence, h.log_time, h.publish_time,
                                {bytes_.data() + c.pos(), static_cast<std::size_t>(c.left())}});
      continue;
    }
    const std::vector<std::uint8_t>* records = chunk_records(i, buffer);
    if (!records) continue;
    const std::uint64_t end = records->size();
    std::uint64_t pos = 0;
    try {
      while (pos < end) {
        if (end - pos < kRecordPrefixBytes) throw Bad{pos, "truncated record prefix"};
        const std::uint8_t op = (*records)[pos];
        std::uint64_t len;
        std::memcpy(&len, records->data() + pos + 1, 8);
        if (len > end - pos - kRecordPrefixBytes)
          throw Bad{pos, record_name(op) + " record runs past the chunk (" + std::to_string(len) + " bytes)"};
        Cursor c(records->data(), pos + kRecordPrefixBytes, pos + kRecordPrefixBytes + len);
        switch (static_cast<Opcode>(op)) {
          case Opcode::kSchema: add_schema(parse_schema(c), it.offset); break;
          case Opcode::kChannel: add_channel(parse_channel(c), it.offset); break;
          case Opcode::kMessage: {
            const MessageHead h = parse_message_head(c);
            const auto ch = channels_.find(h.channel_id);
            if (ch == channels_.end()) throw Bad{pos, "Message on unknown channel " + std::to_string(h.channel_id)};
            if (visit)
              visit(i, pos, MessageView{&ch->second, h.sequence, h.log_time, h.publish_time,
                                        {records->data() + c.pos(), static_cast<std::size_t>(c.left())}});
            break;
          }
          default:
            if (!is_application_opcode(op)) throw Bad{pos, record_name(op) + " record inside a chunk"};
            break;
        }
        pos += kRecordPrefixBytes + len;
      }
    } catch (const Bad& b) {
      problem(it.offset, "in the Chunk's records at byte " + std::to_string(b.offset) + ": " + b.what);
    }
  }
}

void McapReader::read_messages(const Visitor& visit) {
  pass([&](std::size_t, std::uint64_t, const MessageView& m) { visit(m); });
}

void McapReader::read_messages_by_time(const Visitor& visit) {
  struct Entry {
    std::uint64_t log_time;
    std::size_t item;
    std::uint64_t offset;  // in the chunk's records
    std::uint16_t channel;
  };
  std::vector<Entry> entries;
  std::map<std::uint64_t, std::size_t> item_at;  // file offset -> item
  for (std::size_t i = 0; i < items_.size(); ++i) item_at[items_[i].offset] = i;

  if (chunk_indexes_.empty() && chunk_count() != 0) {
    // No indexes to go by: read in file order, then sort copies.
    struct Owned {
      MessageView view;
      std::vector<std::uint8_t> data;
    };
    std::vector<Owned> all;
    read_messages([&](const MessageView& m) { all.push_back({m, {m.data.begin(), m.data.end()}}); });
    std::stable_sort(all.begin(), all.end(), [](const Owned& a, const Owned& b) { return a.view.log_time < b.view.log_time; });
    for (Owned& o : all) {
      o.view.data = o.data;
      visit(o.view);
    }
    return;
  }
  for (const ChunkIndex& ci : chunk_indexes_) {
    const auto found = item_at.find(ci.chunk_start_offset);
    if (found == item_at.end() || !items_[found->second].is_chunk) {
      problem(ci.chunk_start_offset, "a ChunkIndex points here, but no Chunk record starts here");
      continue;
    }
    for (const auto& [channel, mi] : ci.message_index_offsets) {
      try {
        if (mi > bytes_.size() || bytes_.size() - mi < kRecordPrefixBytes || bytes_[mi] != static_cast<std::uint8_t>(Opcode::kMessageIndex))
          throw Bad{mi, "a ChunkIndex points here for channel " + std::to_string(channel) + ", but no MessageIndex record starts here"};
        std::uint64_t len;
        std::memcpy(&len, bytes_.data() + mi + 1, 8);
        if (len > bytes_.size() - mi - kRecordPrefixBytes) throw Bad{mi, "MessageIndex record runs past the end of the file"};
        Cursor c(bytes_.data(), mi + kRecordPrefixBytes, mi + kRecordPrefixBytes + len);
        const auto id = c.get<std::uint16_t>("MessageIndex channel_id");
        if (id != channel)
          throw Bad{mi, "MessageIndex is for channel " + std::to_string(id) + ", the ChunkIndex says " + std::to_string(channel)};
        Cursor e = c.map("MessageIndex records");
        while (!e.done()) {
          const auto t = e.get<std::uint64_t>("MessageIndex log_time");
          const auto off = e.get<std::uint64_t>("MessageIndex offset");
          entries.push_back({t, found->second, off, channel});
        }
      } catch (const Bad& b) {
        problem(b.offset, b.what);
      }
    }
  }
  // Messages outside chunks are not indexed: take them from the data section.
  for (std::size_t i = 0; i < items_.size(); ++i) {
    if (items_[i].is_chunk) continue;
    Cursor c(bytes_.data(), items_[i].offset + kRecordPrefixBytes, items_[i].offset + items_[i].length);
    const MessageHead h = parse_message_head(c);
    entries.push_back({h.log_time, i, 0, h.channel_id});
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    if (a.log_time != b.log_time) return a.log_time < b.log_time;
    if (a.item != b.item) return a.item < b.item;
    return a.offset < b.offset;
  });

  // A few decompressed chunks, most recently used first (chunks overlap in time only near their ends).
  std::list<std::pair<std::size_t, std::vector<std::uint8_t>>> cache;
  std::vector<std::uint8_t> scratch;
  for (const Entry& e : entries) {
    const Item& it = items_[e.item];
    try {
      const std::uint8_t* base;
      std::uint64_t size, pos;
      if (!it.is_chunk) {
        base = bytes_.data();
        size = it.offset + it.length;
        pos = it.offset;
      } else {
        auto hit = std::find_if(cache.begin(), cache.end(), [&](const auto& p) { return p.first == e.item; });
        if (hit == cache.end()) {
          if (!chunk_records(e.item, scratch)) continue;
          if (cache.size() == 4) cache.pop_back();
          cache.emplace_front(e.item, std::move(scratch));
          scratch = {};
        } else if (hit != cache.begin()) {
          cache.splice(cache.begin(), cache, hit);
        }
        base = cache.front().second.data();
        size = cache.front().second.size();
        pos = e.offset;
      }
      const std::uint64_t where = it.is_chunk ? it.offset : pos;
      if (pos > size || size - pos < kRecordPrefixBytes || base[pos] != static_cast<std::uint8_t>(Opcode::kMessage))
        throw Bad{where, "the MessageIndex for channel " + std::to_string(e.channel) + " points at byte " +
                             std::to_string(pos) + ", where no Message record starts"};
      std::uint64_t len;
      std::memcpy(&len, base + pos + 1, 8);
      if (len > size - pos - kRecordPrefixBytes) throw Bad{where, "indexed Message record runs past its chunk"};
      Cursor c(base, pos + kRecordPrefixBytes, pos + kRecordPrefixBytes + len);
      const MessageHead h = parse_message_head(c);
      if (h.channel_id != e.channel || h.log_time != e.log_time)
        throw Bad{where, "the MessageIndex entry (channel " + std::to_string(e.channel) + ", log_time " +
                             std::to_string(e.log_time) + ") disagrees with the Message at byte " + std::to_string(pos)};
      const auto ch = channels_.find(h.channel_id);
      if (ch == channels_.end()) throw Bad{where, "Message on unknown channel " + std::to_string(h.channel_id)};
      visit(MessageView{&ch->second, h.sequence, h.log_time, h.publish_time,
                        {base + c.pos(), static_cast<std::size_t>(c.left())}});
    } catch (const Bad& b) {
      problem(b.offset, b.what);
    }
  }
}

std::vector<std::string> McapReader::check_summary() {
  std::vector<std::string> out;
  auto note = [&](std::uint64_t offset, const std::string& what) {
    out.push_back(name_ + ": offset " + std::to_string(offset) + ": " + what);
  };
  const bool saved_strict = options_.strict;
  const std::size_t saved_problems = problems_.size();
  options_.strict = false;

  // What the data holds: per chunk, per channel, the (log_time, offset) of each message.
  std::map<std::size_t, std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>>> per_chunk;
  std::map<std::uint16_t, std::uint64_t> counts;
  std::uint64_t n = 0, t0 = 0, t1 = 0;
  pass([&](std::size_t item, std::uint64_t offset, const MessageView& m) {
    if (items_[item].is_chunk) per_chunk[item][m.channel->id].emplace_back(m.log_time, offset);
    ++counts[m.channel->id];
    t0 = n == 0 ? m.log_time : std::min(t0, m.log_time);
    t1 = n == 0 ? m.log_time : std::max(t1, m.log_time);
    ++n;
  });
  for (std::size_t i = saved_problems; i < problems_.size(); ++i) out.push_back(problems_[i]);
  problems_.resize(saved_problems);
  options_.strict = saved_strict;

  const std::uint64_t at = bytes_.size();
  if (statistics_) {
    const Statistics& s = *statistics_;
    auto cmp = [&](const char* what, std::uint64_t file, std::uint64_t data) {
      if (file != data)
        note(at, std::string("Statistics ") + what + " is " + std::to_string(file) + ", the data has " + std::to_string(data));
    };
    cmp("message_count", s.message_count, n);
    cmp("chunk_count", s.chunk_count, chunk_count());
    cmp("schema_count", s.schema_count, schemas_.size());
    cmp("channel_count", s.channel_count, channels_.size());
    if (n != 0) {
      cmp("message_start_time", s.message_start_time, t0);
      cmp("message_end_time", s.message_end_time, t1);
    }
    for (const auto& [id, c] : counts) {
      const auto f = s.channel_message_counts.find(id);
      cmp(("channel_message_counts[" + std::to_string(id) + "]").c_str(), f == s.channel_message_counts.end() ? 0 : f->second, c);
    }
    for (const auto& [id, c] : s.channel_message_counts)
      if (!counts.count(id)) cmp(("channel_message_counts[" + std::to_string(id) + "]").c_str(), c, 0);
  }
  if (!has_summary_) return out;

  std::map<std::uint64_t, const ChunkIndex*> index_at;
  for (const ChunkIndex& ci : chunk_indexes_) index_at[ci.chunk_start_offset] = &ci;
  for (std::size_t i = 0; i < items_.size(); ++i) {
    const Item& it = items_[i];
    if (!it.is_chunk) continue;
    const auto f = index_at.find(it.offset);
    if (f == index_at.end()) {
      note(it.offset, "Chunk has no ChunkIndex");
      continue;
    }
    const ChunkIndex& ci = *f->second;
    index_at.erase(f);
    auto cmp = [&](const char* what, std::uint64_t idx, std::uint64_t chunk) {
      if (idx != chunk)
        note(it.offset, std::string("ChunkIndex ") + what + " is " + std::to_string(idx) + ", the Chunk has " + std::to_string(chunk));
    };
    cmp("message_start_time", ci.message_start_time, it.start_time);
    cmp("message_end_time", ci.message_end_time, it.end_time);
    cmp("chunk_length", ci.chunk_length, it.length);
    cmp("compressed_size", ci.compressed_size, it.records_size);
    cmp("uncompressed_size", ci.uncompressed_size, it.uncompressed_size);
    if (ci.compression != it.compression) note(it.offset, "ChunkIndex compression differs from the Chunk's");
    const auto& present = per_chunk[i];
    for (const auto& [channel, msgs] : present) {
      if (!ci.message_index_offsets.count(channel))
        note(it.offset, "ChunkIndex lists no MessageIndex for channel " + std::to_string(channel) + ", which has messages here");
    }
    for (const auto& [channel, mi] : ci.message_index_offsets) {
      std::vector<std::pair<std::uint64_t, std::uint64_t>> listed;
      try {
        if (mi > bytes_.size() || bytes_.size() - mi < kRecordPrefixBytes ||
            bytes_[mi] != static_cast<std::uint8_t>(Opcode::kMessageIndex))
          throw Bad{mi, "no MessageIndex record where the ChunkIndex points"};
        std::uint64_t len;
        std::memcpy(&len, bytes_.data() + mi + 1, 8);
        if (len > bytes_.size() - mi - kRecordPrefixBytes) throw Bad{mi, "MessageIndex runs past the end of the file"};
        Cursor c(bytes_.data(), mi + kRecordPrefixBytes, mi + kRecordPrefixBytes + len);
        if (c.get<std::uint16_t>("MessageIndex channel_id") != channel) throw Bad{mi, "MessageIndex is for another channel"};
        Cursor e = c.map("MessageIndex records");
        while (!e.done()) {
          const auto t = e.get<std::uint64_t>("MessageIndex log_time");
          listed.emplace_back(t, e.get<std::uint64_t>("MessageIndex offset"));
        }
      } catch (const Bad& b) {
        note(b.offset, b.what);
        continue;
      }
      const auto p = present.find(channel);
      const auto empty = std::vector<std::pair<std::uint64_t, std::uint64_t>>{};
      const auto& actual = p == present.end() ? empty : p->second;
      auto sorted = listed;
      std::stable_sort(sorted.begin(), sorted.end());
      auto actual_sorted = actual;
      std::stable_sort(actual_sorted.begin(), actual_sorted.end());
      if (sorted != actual_sorted)
        note(mi, "MessageIndex for channel " + std::to_string(channel) + " lists " + std::to_string(listed.size()) +
                     " entries that do not match the chunk's " + std::to_string(actual.size()) + " messages");
    }
  }
  for (const auto& [offset, ci] : index_at) note(offset, "ChunkIndex points at no Chunk");
  return out;
}

}  // namespace netpen::mcap
