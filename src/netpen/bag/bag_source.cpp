#include "netpen/bag/bag_source.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include "netpen/mcap/reader.hpp"

namespace netpen::bag {

namespace {

std::string megabytes(std::uint64_t bytes) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f MB", static_cast<double>(bytes) * 1e-6);
  return b;
}

[[noreturn]] void missing_topic(const std::string& path, const std::string& name, const std::vector<TopicInfo>& topics) {
  std::string list;
  for (const TopicInfo& t : topics) list += (list.empty() ? "" : ", ") + t.topic + " (" + t.type + ")";
  throw BagError(path + ": topic " + name + " is not in the bag; it holds: " + (list.empty() ? "no topics" : list));
}

class Ros1Source final : public BagSource {
 public:
  Ros1Source(std::string path, Ros1BagReader reader) : path_(std::move(path)), reader_(std::move(reader)) {
    const auto stats = reader_.connection_stats();
    std::map<std::string, TopicInfo> by_topic;
    for (const auto& [id, c] : reader_.connections()) {
      TopicInfo& t = by_topic[c.topic];
      if (t.topic.empty()) {
        t.topic = c.topic;
        t.type = c.type;
        t.md5sum = c.md5sum;
        t.encoding = Encoding::kRos1;
        t.encoding_name = "ros1";
      } else if (t.type != c.type || t.md5sum != c.md5sum) {
        mixed_.push_back(path_ + ": topic " + c.topic + " is recorded with two types (" + t.type + ", " + c.type +
                         "); only " + t.type + " is read");
        continue;
      }
      conns_[c.topic].insert(id);
      if (const auto it = stats.find(id); it != stats.end() && it->second.count > 0) {
        t.first_ns = t.count == 0 ? it->second.first_ns : std::min(t.first_ns, it->second.first_ns);
        t.last_ns = std::max(t.last_ns, it->second.last_ns);
        t.count += it->second.count;
      }
    }
    for (auto& [name, t] : by_topic) topics_.push_back(std::move(t));
  }
  const std::string& path() const override { return path_; }
  std::string format() const override {
    return std::string("ROS 1 bag 2.0, ") + std::to_string(reader_.chunk_count()) + " chunk(s), " +
           (reader_.used_index() ? "read through its index" : "read by a linear scan (no usable index)");
  }
  std::vector<std::string> compression() const override {
    std::vector<std::string> out;
    for (const auto& [name, s] : reader_.compression())
      out.push_back(name + ": " + std::to_string(s.chunks) + " chunk(s), " + megabytes(s.compressed_bytes) + " stored, " +
                    megabytes(s.uncompressed_bytes) + " uncompressed");
    return out;
  }
  const std::vector<TopicInfo>& topics() const override { return topics_; }
  void read(const std::vector<std::string>& names, const Visitor& visit) override {
    std::set<std::uint32_t> ids;
    std::map<std::uint32_t, const TopicInfo*> info;
    for (const std::string& n : names) {
      const TopicInfo& t = topic(n);
      for (const std::uint32_t id : conns_.at(n)) ids.insert(id), info[id] = &t;
    }
    if (ids.empty()) return;
    reader_.read_messages(ids, [&](const Ros1Message& m) { visit(BagMessage{info.at(m.connection->id), m.time_ns, m.data}); });
  }
  std::vector<std::string> problems() const override {
    std::vector<std::string> p = reader_.problems();
    p.insert(p.end(), mixed_.begin(), mixed_.end());
    return p;
  }

 private:
  std::string path_;
  Ros1BagReader reader_;
  std::vector<TopicInfo> topics_;
  std::map<std::string, std::set<std::uint32_t>> conns_;
  std::vector<std::string> mixed_;
};

class McapSource final : public BagSource {
 public:
  explicit McapSource(const std::filesystem::path& path)
      : path_(path.string()), reader_(mcap::McapReader::open(path, lenient())) {
    std::map<std::uint16_t, TopicInfo> by_channel;
    for (const auto& [id, c] : reader_.channels()) {
      TopicInfo t;
      t.topic = c.topic;
      const auto s = reader_.schemas().find(c.schema_id);
      t.type = s == reader_.schemas().end() ? "(no schema)" : s->second.name;
      const std::string schema_encoding = s == reader_.schemas().end() ? "none" : s->second.encoding;
      t.encoding_name = c.message_encoding + " / " + schema_encoding;
      t.encoding = c.message_encoding == "cdr" && schema_encoding == "ros2msg" ? Encoding::kCdr : Encoding::kOther;
      by_channel[id] = t;
    }
    // One pass for the counts and the time span of each channel (the Statistics record has no spans).
    reader_.read_messages([&](const mcap::MessageView& m) {
      TopicInfo& t = by_channel[m.channel->id];
      const auto time = static_cast<Time>(m.log_time);
      t.first_ns = t.count == 0 ? time : std::min(t.first_ns, time);
      t.last_ns = std::max(t.last_ns, time);
      ++t.count;
    });
    std::map<std::string, TopicInfo> by_topic;
    for (auto& [id, t] : by_channel) {
      auto [it, inserted] = by_topic.emplace(t.topic, t);
      if (!inserted) {
        if (it->second.type != t.type) {
          mixed_.push_back(path_ + ": topic " + t.topic + " is recorded with two types (" + it->second.type + ", " + t.type +
                           "); only " + it->second.type + " is read");
          continue;
        }
        if (t.count) {
          it->second.first_ns = it->second.count ? std::min(it->second.first_ns, t.first_ns) : t.first_ns;
          it->second.last_ns = std::max(it->second.last_ns, t.last_ns);
          it->second.count += t.count;
        }
      }
      channels_[t.topic].insert(id);
    }
    for (auto& [name, t] : by_topic) topics_.push_back(std::move(t));
  }
  const std::string& path() const override { return path_; }
  std::string format() const override {
    return "MCAP, profile " + (reader_.profile().empty() ? std::string("(none)") : reader_.profile()) + ", " +
           std::to_string(reader_.chunk_count()) + " chunk(s)" + (reader_.has_summary() ? "" : ", no summary section");
  }
  std::vector<std::string> compression() const override {
    std::map<std::string, std::array<std::uint64_t, 3>> by;
    for (const auto& c : reader_.chunk_indexes()) {
      auto& s = by[c.compression.empty() ? "none" : c.compression];
      ++s[0], s[1] += c.compressed_size, s[2] += c.uncompressed_size;
    }
    std::vector<std::string> out;
    for (const auto& [name, s] : by)
      out.push_back(name + ": " + std::to_string(s[0]) + " chunk(s), " + megabytes(s[1]) + " stored, " + megabytes(s[2]) +
                    " uncompressed");
    if (out.empty() && reader_.chunk_count() > 0) out.push_back("(no chunk indexes)");
    return out;
  }
  const std::vector<TopicInfo>& topics() const override { return topics_; }
  void read(const std::vector<std::string>& names, const Visitor& visit) override {
    std::map<std::uint16_t, const TopicInfo*> info;
    for (const std::string& n : names) {
      const TopicInfo& t = topic(n);
      for (const std::uint16_t id : channels_.at(n)) info[id] = &t;
    }
    if (info.empty()) return;
    reader_.read_messages_by_time([&](const mcap::MessageView& m) {
      const auto it = info.find(m.channel->id);
      if (it != info.end()) visit(BagMessage{it->second, static_cast<Time>(m.log_time), m.data});
    });
  }
  std::vector<std::string> problems() const override {
    // The counting pass and each read() see the same damage: each problem once.
    std::vector<std::string> p;
    for (const auto& s : reader_.problems())
      if (std::find(p.begin(), p.end(), s) == p.end()) p.push_back(s);
    p.insert(p.end(), mixed_.begin(), mixed_.end());
    return p;
  }

 private:
  static mcap::ReadOptions lenient() {
    mcap::ReadOptions o;
    o.strict = false;
    return o;
  }
  std::string path_;
  mcap::McapReader reader_;
  std::vector<TopicInfo> topics_;
  std::map<std::string, std::set<std::uint16_t>> channels_;
  std::vector<std::string> mixed_;
};

}  // namespace

const TopicInfo& BagSource::topic(const std::string& name) const {
  for (const TopicInfo& t : topics())
    if (t.topic == name) return t;
  missing_topic(path(), name, topics());
}

std::unique_ptr<BagSource> ros1_bag_from_bytes(std::vector<std::uint8_t> bytes, std::string name,
                                               const Ros1ReadOptions& options) {
  Ros1BagReader reader = Ros1BagReader::from_bytes(std::move(bytes), name, options);
  return std::make_unique<Ros1Source>(std::move(name), std::move(reader));
}

std::unique_ptr<BagSource> open_bag(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BagError(path.string() + ": offset 0: cannot open the file");
  char head[13] = {};
  in.read(head, sizeof head);
  const std::string h(head, static_cast<std::size_t>(in.gcount()));
  if (h.rfind("#ROSBAG V", 0) == 0) return std::make_unique<Ros1Source>(path.string(), Ros1BagReader::open(path));
  if (h.size() >= 5 && h[0] == '\x89' && h.compare(1, 4, "MCAP") == 0) return std::make_unique<McapSource>(path);
  if (h.size() >= 3 && h.compare(0, 3, "BZh") == 0)
    throw BagError(path.string() + ": offset 0: a bzip2-compressed file, not a bag: decompress it first (bunzip2 -k)");
  throw BagError(path.string() + ": offset 0: neither a ROS 1 bag (\"#ROSBAG V2.0\") nor an MCAP file");
}

}  // namespace netpen::bag
