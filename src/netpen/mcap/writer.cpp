#include "netpen/mcap/writer.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "netpen/io/atomic_stream.hpp"
#include "netpen/mcap/bytes.hpp"
#include "netpen/mcap/crc32.hpp"
#include "netpen/mcap/lz4.hpp"
#include "netpen/mcap/zstd.hpp"

namespace netpen::mcap {

using detail::begin_record;
using detail::finish_record;
using detail::put;
using detail::put_bytes;
using detail::put_string;

namespace {

void put_schema(std::vector<std::uint8_t>& b, const Schema& s) {
  const std::size_t at = begin_record(b, static_cast<std::uint8_t>(Opcode::kSchema));
  put<std::uint16_t>(b, s.id);
  put_string(b, s.name);
  put_string(b, s.encoding);
  put_string(b, s.data);  // uint32 length + bytes, the same layout as a string
  finish_record(b, at);
}

void put_channel(std::vector<std::uint8_t>& b, const Channel& c) {
  const std::size_t at = begin_record(b, static_cast<std::uint8_t>(Opcode::kChannel));
  put<std::uint16_t>(b, c.id);
  put<std::uint16_t>(b, c.schema_id);
  put_string(b, c.topic);
  put_string(b, c.message_encoding);
  std::uint32_t map_bytes = 0;
  for (const auto& [k, v] : c.metadata) map_bytes += static_cast<std::uint32_t>(8 + k.size() + v.size());
  put<std::uint32_t>(b, map_bytes);
  for (const auto& [k, v] : c.metadata) {
    put_string(b, k);
    put_string(b, v);
  }
  finish_record(b, at);
}

}  // namespace

McapWriter::McapWriter(std::filesystem::path path, WriterOptions options)
    : path_(std::move(path)), options_(std::move(options)) {
  if (options_.chunk_size_bytes == 0) throw std::invalid_argument("McapWriter: chunk_size_bytes must be > 0");
  try {
    file_ = std::make_unique<io::AtomicOutputFile>(
        path_, options_.in_place ? io::AtomicOutputFile::Staging::kInPlace : io::AtomicOutputFile::Staging::kTemporary);
  } catch (const std::runtime_error& e) {
    throw McapError(e.what());
  }
  if (options_.compression == Compression::kZstd) zstd_ = std::make_unique<ZstdCompressor>(options_.zstd_level);
  if (options_.compression == Compression::kLz4) lz4_ = std::make_unique<Lz4Compressor>();
  chunk_.reserve(options_.chunk_size_bytes + (std::size_t{1} << 16));
  out(kMagic.data(), kMagic.size());
  scratch_.clear();
  const std::size_t at = begin_record(scratch_, static_cast<std::uint8_t>(Opcode::kHeader));
  put_string(scratch_, options_.profile);
  put_string(scratch_, options_.library);
  finish_record(scratch_, at);
  out(scratch_.data(), scratch_.size());
}

// Without close(), file_'s destructor discards the temporary (in place: leaves the partial file).
McapWriter::~McapWriter() = default;

void McapWriter::require_open() const {
  if (closed_) throw std::logic_error(path_.string() + ": McapWriter used after close()");
}

void McapWriter::out(const void* p, std::size_t n) {
  try {
    file_->write(p, n);
  } catch (const std::runtime_error& e) {
    throw McapError(e.what());
  }
  data_crc_ = crc32(data_crc_, p, n);
  offset_ += n;
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding, std::string_view data) {
  require_open();
  if (schemas_.size() >= 65535) throw std::length_error(path_.string() + ": more than 65535 schemas");
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), std::string(name), std::string(encoding), std::string(data)};
  put_schema(chunk_, s);
  schemas_.push_back(std::move(s));
  ++stats_.schema_count;
  return schemas_.back().id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                                      const std::vector<std::pair<std::string, std::string>>& metadata) {
  require_open();
  if (schema_id > schemas_.size())
    throw std::invalid_argument(path_.string() + ": channel " + std::string(topic) + " names unknown schema " +
                                std::to_string(schema_id));
  if (channels_.size() >= 65535) throw std::length_error(path_.string() + ": more than 65535 channels");
  Channel c{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, std::string(topic),
            std::string(message_encoding), metadata};
  put_channel(chunk_, c);
  channels_.push_back(std::move(c));
  channel_state_.resize(channels_.size() + 1);
  channel_state_[channels_.back().id].known = true;
  ++stats_.channel_count;
  return channels_.back().id;
}

void McapWriter::write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                       std::span<const std::uint8_t> data) {
  require_open();
  if (channel_id >= channel_state_.size() || !channel_state_[channel_id].known)
    throw std::invalid_argument(path_.string() + ": write on unknown channel " + std::to_string(channel_id));
  ChannelState& st = channel_state_[channel_id];
  if (st.index.empty()) chunk_channels_.push_back(channel_id);
  st.index.push_back(log_time_ns);
  st.index.push_back(chunk_.size());

  put<std::uint8_t>(chunk_, static_cast<std::uint8_t>(Opcode::kMessage));
  put<std::uint64_t>(chunk_, kMessagePrefixBytes + data.size());
  put<std::uint16_t>(chunk_, channel_id);
  put<std::uint32_t>(chunk_, st.next_sequence++);
  put<std::uint64_t>(chunk_, log_time_ns);
  put<std::uint64_t>(chunk_, publish_time_ns);
  put_bytes(chunk_, data.data(), data.size());

  if (!chunk_has_messages_) {
    chunk_start_time_ = chunk_end_time_ = log_time_ns;
    chunk_has_messages_ = true;
  } else {
    chunk_start_time_ = std::min(chunk_start_time_, log_time_ns);
    chunk_end_time_ = std::max(chunk_end_time_, log_time_ns);
  }
  if (stats_.message_count == 0) {
    stats_.message_start_time = stats_.message_end_time = log_time_ns;
  } else {
    stats_.message_start_time = std::min(stats_.message_start_time, log_time_ns);
    stats_.message_end_time = std::max(stats_.message_end_time, log_time_ns);
  }
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  if (chunk_.size() >= options_.chunk_size_bytes) flush_chunk();
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  const std::uint32_t uncompressed_crc = crc32(0, chunk_.data(), chunk_.size());
  const std::span<const std::uint8_t> payload = zstd_  ? zstd_->compress(chunk_)
                                                : lz4_ ? lz4_->compress(chunk_)
                                                       : std::span<const std::uint8_t>(chunk_);
  const char* compression = zstd_ ? "zstd" : lz4_ ? "lz4" : "";

  ChunkIndex ci;
  ci.message_start_time = chunk_has_messages_ ? chunk_start_time_ : 0;
  ci.message_end_time = chunk_has_messages_ ? chunk_end_time_ : 0;
  ci.chunk_start_offset = offset_;
  ci.compression = compression;
  ci.compressed_size = payload.size();
  ci.uncompressed_size = chunk_.size();

  scratch_.clear();
  const std::size_t at = begin_record(scratch_, static_cast<std::uint8_t>(Opcode::kChunk));
  put<std::uint64_t>(scratch_, ci.message_start_time);
  put<std::uint64_t>(scratch_, ci.message_end_time);
  put<std::uint64_t>(scratch_, chunk_.size());
  put<std::uint32_t>(scratch_, uncompressed_crc);
  put_string(scratch_, compression);
  put<std::uint64_t>(scratch_, payload.size());
  const std::uint64_t len = scratch_.size() - at - kRecordPrefixBytes + payload.size();
  std::memcpy(scratch_.data() + at + 1, &len, 8);
  out(scratch_.data(), scratch_.size());
  out(payload.data(), payload.size());
  ci.chunk_length = offset_ - ci.chunk_start_offset;

  // One MessageIndex per channel that has messages in the chunk, in channel order.
  const std::uint64_t indexes_start = offset_;
  std::sort(chunk_channels_.begin(), chunk_channels_.end());
  for (const std::uint16_t id : chunk_channels_) {
    std::vector<std::uint64_t>& index = channel_state_[id].index;
    scratch_.clear();
    const std::size_t mat = begin_record(scratch_, static_cast<std::uint8_t>(Opcode::kMessageIndex));
    put<std::uint16_t>(scratch_, id);
    put<std::uint32_t>(scratch_, static_cast<std::uint32_t>(index.size() * 8));
    put_bytes(scratch_, index.data(), index.size() * 8);  // (log_time u64, offset u64) pairs
    finish_record(scratch_, mat);
    ci.message_index_offsets[id] = offset_;
    out(scratch_.data(), scratch_.size());
    index.clear();
  }
  ci.message_index_length = offset_ - indexes_start;
  chunk_indexes_.push_back(std::move(ci));
  if (options_.in_place) {  // the chunk and its indexes reach the OS whole: what a SIGKILL cannot take
    try {
      file_->flush();
    } catch (const std::runtime_error& e) {
      throw McapError(e.what());
    }
  }
  ++stats_.chunk_count;

  chunk_.clear();
  chunk_channels_.clear();
  chunk_has_messages_ = false;
}

void McapWriter::close() {
  require_open();
  flush_chunk();

  scratch_.clear();
  std::size_t at = begin_record(scratch_, static_cast<std::uint8_t>(Opcode::kDataEnd));
  put<std::uint32_t>(scratch_, data_crc_);
  finish_record(scratch_, at);
  out(scratch_.data(), scratch_.size());

  // The summary section, each group of records once, then a SummaryOffset per group.
  const std::uint64_t summary_start = offset_;
  std::vector<std::uint8_t> summary;
  struct Group {
    Opcode opcode;
    std::size_t begin, end;
  };
  std::vector<Group> groups;
  auto group = [&](Opcode op, auto&& emit) {
    const std::size_t begin = summary.size();
    emit();
    if (summary.size() != begin) groups.push_back({op, begin, summary.size()});
  };
  group(Opcode::kSchema, [&] {
    for (const Schema& s : schemas_) put_schema(summary, s);
  });
  group(Opcode::kChannel, [&] {
    for (const Channel& c : channels_) put_channel(summary, c);
  });
  group(Opcode::kStatistics, [&] {
    const std::size_t sat = begin_record(summary, static_cast<std::uint8_t>(Opcode::kStatistics));
    put<std::uint64_t>(summary, stats_.message_count);
    put<std::uint16_t>(summary, stats_.schema_count);
    put<std::uint32_t>(summary, stats_.channel_count);
    put<std::uint32_t>(summary, stats_.attachment_count);
    put<std::uint32_t>(summary, stats_.metadata_count);
    put<std::uint32_t>(summary, stats_.chunk_count);
    put<std::uint64_t>(summary, stats_.message_start_time);
    put<std::uint64_t>(summary, stats_.message_end_time);
    put<std::uint32_t>(summary, static_cast<std::uint32_t>(stats_.channel_message_counts.size() * 10));
    for (const auto& [id, n] : stats_.channel_message_counts) {
      put<std::uint16_t>(summary, id);
      put<std::uint64_t>(summary, n);
    }
    finish_record(summary, sat);
  });
  group(Opcode::kChunkIndex, [&] {
    for (const ChunkIndex& ci : chunk_indexes_) {
      const std::size_t cat = begin_record(summary, static_cast<std::uint8_t>(Opcode::kChunkIndex));
      put<std::uint64_t>(summary, ci.message_start_time);
      put<std::uint64_t>(summary, ci.message_end_time);
      put<std::uint64_t>(summary, ci.chunk_start_offset);
      put<std::uint64_t>(summary, ci.chunk_length);
      put<std::uint32_t>(summary, static_cast<std::uint32_t>(ci.message_index_offsets.size() * 10));
      for (const auto& [id, off] : ci.message_index_offsets) {
        put<std::uint16_t>(summary, id);
        put<std::uint64_t>(summary, off);
      }
      put<std::uint64_t>(summary, ci.message_index_length);
      put_string(summary, ci.compression);
      put<std::uint64_t>(summary, ci.compressed_size);
      put<std::uint64_t>(summary, ci.uncompressed_size);
      finish_record(summary, cat);
    }
  });
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const Group& g : groups) {
    const std::size_t oat = begin_record(summary, static_cast<std::uint8_t>(Opcode::kSummaryOffset));
    put<std::uint8_t>(summary, static_cast<std::uint8_t>(g.opcode));
    put<std::uint64_t>(summary, summary_start + g.begin);
    put<std::uint64_t>(summary, g.end - g.begin);
    finish_record(summary, oat);
  }
  // Footer; its CRC covers the summary section and the footer up to the CRC field.
  put<std::uint8_t>(summary, static_cast<std::uint8_t>(Opcode::kFooter));
  put<std::uint64_t>(summary, 20);  // summary_start, summary_offset_start, summary_crc
  put<std::uint64_t>(summary, summary_start);
  put<std::uint64_t>(summary, summary_offset_start);
  put<std::uint32_t>(summary, crc32(0, summary.data(), summary.size()));
  put_bytes(summary, kMagic.data(), kMagic.size());
  out(summary.data(), summary.size());
  try {
    file_->commit();
  } catch (const std::runtime_error& e) {
    throw McapError(e.what());
  }
  closed_ = true;
}

const char* to_string(Compression c) {
  switch (c) {
    case Compression::kNone: return "none";
    case Compression::kZstd: return "zstd";
    case Compression::kLz4: return "lz4";
  }
  return "?";
}

Compression parse_compression(std::string_view name) {
  if (name == "none") return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  throw std::invalid_argument("MCAP compression '" + std::string(name) + "' is not one of zstd, lz4, none");
}

}  // namespace netpen::mcap
