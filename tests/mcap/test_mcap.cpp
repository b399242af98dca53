#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "netpen/mcap/crc32.hpp"
#include "netpen/mcap/lz4.hpp"
#include "netpen/mcap/reader.hpp"
#include "netpen/mcap/writer.hpp"
#include "netpen/mcap/zstd.hpp"

namespace netpen::mcap {
namespace {

std::filesystem::path temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("netpen_test_mcap_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

std::uint32_t crc32_bitwise(const std::vector<std::uint8_t>& b) {  // the textbook definition
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::uint8_t x : b) {
    c ^= x;
    for (int i = 0; i < 8; ++i) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
  }
  return ~c;
}

TEST(Crc32, KnownValueIncrementalAndAgainstBitwiseDefinition) {
  EXPECT_EQ(crc32(0, "123456789", 9), 0xCBF43926u);  // the standard check value
  EXPECT_EQ(crc32(0, "", 0), 0u);
  std::mt19937 rng(7);
  for (std::size_t n : {1u, 7u, 8u, 9u, 63u, 1000u, 4099u}) {
    std::vector<std::uint8_t> b(n);
    for (auto& x : b) x = static_cast<std::uint8_t>(rng());
    const std::uint32_t whole = crc32(0, b.data(), n);
    EXPECT_EQ(whole, crc32_bitwise(b)) << n;
    const std::size_t cut = n / 3;
    EXPECT_EQ(crc32(crc32(0, b.data(), cut), b.data() + cut, n - cut), whole) << n;
  }
}

TEST(Zstd, RoundTripAndBadInput) {
  std::vector<std::uint8_t> in(200000);
  std::mt19937 rng(3);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = static_cast<std::uint8_t>(i % 251 < 200 ? i % 7 : rng());
  ZstdCompressor z(1);
  const auto c = z.compress(in);
  std::vector<std::uint8_t> comp(c.begin(), c.end());
  EXPECT_LT(comp.size(), in.size());
  std::vector<std::uint8_t> out;
  EXPECT_EQ(zstd_decompress(comp, in.size(), out), "");
  EXPECT_EQ(out, in);
  EXPECT_NE(zstd_decompress(comp, in.size() - 1, out), "");  // recorded size too small
  EXPECT_NE(zstd_decompress(comp, in.size() + 1, out), "");  // too large
  std::vector<std::uint8_t> cut(comp.begin(), comp.begin() + static_cast<std::ptrdiff_t>(comp.size() / 2));
  EXPECT_NE(zstd_decompress(cut, in.size(), out), "");
  std::vector<std::uint8_t> garbage(100, 0x5A);
  EXPECT_NE(zstd_decompress(garbage, 1000, out), "");
  // An empty input compresses to a frame that decompresses to nothing.
  const auto e = z.compress({});
  std::vector<std::uint8_t> ecomp(e.begin(), e.end());
  EXPECT_EQ(zstd_decompress(ecomp, 0, out), "");
  EXPECT_TRUE(out.empty());
}

TEST(Lz4, RoundTripAndBadInput) {
  std::vector<std::uint8_t> in(200000);
  std::mt19937 rng(3);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = static_cast<std::uint8_t>(i % 251 < 200 ? i % 7 : rng());
  Lz4Compressor z;
  const auto c = z.compress(in);
  std::vector<std::uint8_t> comp(c.begin(), c.end());
  EXPECT_LT(comp.size(), in.size());
  // The LZ4 frame magic (lz4 frame format, section 2: 0x184D2204 little-endian).
  ASSERT_GE(comp.size(), 4u);
  EXPECT_EQ(comp[0], 0x04);
  EXPECT_EQ(comp[1], 0x22);
  EXPECT_EQ(comp[2], 0x4D);
  EXPECT_EQ(comp[3], 0x18);
  std::vector<std::uint8_t> out;
  EXPECT_EQ(lz4_decompress(comp, in.size(), out), "");
  EXPECT_EQ(out, in);
  // The compressor is reused: a second, different input comes out right too.
  std::vector<std::uint8_t> in2(5000, 0x33);
  const auto c2 = z.compress(in2);
  std::vector<std::uint8_t> comp2(c2.begin(), c2.end());
  EXPECT_EQ(lz4_decompress(comp2, in2.size(), out), "");
  EXPECT_EQ(out, in2);
  EXPECT_NE(lz4_decompress(comp, in.size() - 1, out), "");  // recorded size too small
  EXPECT_NE(lz4_decompress(comp, in.size() + 1, out), "");  // too large
  std::vector<std::uint8_t> cut(comp.begin(), comp.begin() + static_cast<std::ptrdiff_t>(comp.size() / 2));
  EXPECT_NE(lz4_decompress(cut, in.size(), out), "");
  std::vector<std::uint8_t> flipped = comp;
  flipped[flipped.size() / 2] ^= 0x10;  // caught by the block decoder or the frame's content checksum
  EXPECT_NE(lz4_decompress(flipped, in.size(), out), "");
  std::vector<std::uint8_t> garbage(100, 0x5A);
  EXPECT_NE(lz4_decompress(garbage, 1000, out), "");
  // A stated size LZ4 cannot reach from this much data is refused before anything is allocated.
  const std::string lie = lz4_decompress(garbage, std::uint64_t{1} << 40, out);
  EXPECT_NE(lie.find("cannot expand to the stated"), std::string::npos) << lie;
  // An empty input compresses to a frame that decompresses to nothing.
  const auto e = z.compress({});
  std::vector<std::uint8_t> ecomp(e.begin(), e.end());
  EXPECT_EQ(lz4_decompress(ecomp, 0, out), "");
  EXPECT_TRUE(out.empty());
}

struct Written {
  std::uint16_t channel;
  std::uint64_t log_time, publish_time;
  std::vector<std::uint8_t> data;
};

// Writes three channels with messages of varied sizes whose log times are not monotonic.
std::vector<Written> write_sample(const std::filesystem::path& path, const WriterOptions& opt, int n = 500) {
  McapWriter w(path, opt);
  const auto s1 = w.add_schema("test/msg/A", "ros2msg", "int32 a\n");
  const auto s2 = w.add_schema("test/msg/B", "ros2msg", "string b\n");
  const auto c1 = w.add_channel(s1, "/a", "cdr");
  const auto c2 = w.add_channel(s2, "/b", "cdr", {{"offered_qos_profiles", ""}, {"k", "v"}});
  const auto c3 = w.add_channel(s1, "/c", "cdr");
  std::vector<Written> all;
  std::mt19937 rng(11);
  for (int i = 0; i < n; ++i) {
    const std::uint16_t ch = i % 5 == 0 ? c3 : (i % 2 ? c1 : c2);
    Written m{ch, static_cast<std::uint64_t>(1'000'000'000 + i * 1000 + (i % 7) * 300), static_cast<std::uint64_t>(5 + i), {}};
    m.data.resize(rng() % 300);
    for (auto& b : m.data) b = static_cast<std::uint8_t>(rng());
    w.write(m.channel, m.log_time, m.publish_time, m.data);
    all.push_back(std::move(m));
  }
  if (!opt.in_place) {
    EXPECT_FALSE(std::filesystem::exists(path)) << "the file must appear only at close()";
  }
  w.close();
  return all;
}

class RoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(RoundTrip, WriterToReaderFileOrderTimeOrderAndSummary) {
  const auto dir = temp_dir(std::string("rt_") + to_string(GetParam()));
  const auto path = dir / "a.mcap";
  WriterOptions opt;
  opt.compression = GetParam();
  opt.chunk_size_bytes = 4096;
  const std::vector<Written> all = write_sample(path, opt);

  McapReader r = McapReader::open(path);
  EXPECT_EQ(r.profile(), "ros2");
  EXPECT_EQ(r.library(), "netpen");
  ASSERT_TRUE(r.has_summary());
  ASSERT_EQ(r.schemas().size(), 2u);
  ASSERT_EQ(r.channels().size(), 3u);
  EXPECT_EQ(r.channels().at(2).metadata.size(), 2u);
  EXPECT_EQ(r.channels().at(2).metadata[1].second, "v");
  ASSERT_TRUE(r.statistics().has_value());
  const Statistics& st = *r.statistics();
  EXPECT_EQ(st.message_count, all.size());
  EXPECT_EQ(st.chunk_count, r.chunk_count());
  EXPECT_GT(st.chunk_count, 5u);
  EXPECT_EQ(r.chunk_indexes().size(), st.chunk_count);
  EXPECT_EQ(st.channel_message_counts.at(3), 100u);
  EXPECT_EQ(st.message_start_time, 1'000'000'000u);

  std::size_t i = 0;
  std::vector<std::uint32_t> seq(4, 0);
  r.read_messages([&](const MessageView& m) {
    ASSERT_LT(i, all.size());
    EXPECT_EQ(m.channel->id, all[i].channel);
    EXPECT_EQ(m.log_time, all[i].log_time);
    EXPECT_EQ(m.publish_time, all[i].publish_time);
    EXPECT_EQ(m.sequence, seq[m.channel->id]++);
    EXPECT_TRUE(std::equal(m.data.begin(), m.data.end(), all[i].data.begin(), all[i].data.end())) << i;
    ++i;
  });
  EXPECT_EQ(i, all.size());

  std::vector<Written> sorted = all;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Written& a, const Written& b) { return a.log_time < b.log_time; });
  i = 0;
  r.read_messages_by_time([&](const MessageView& m) {
    ASSERT_LT(i, sorted.size());
    EXPECT_EQ(m.log_time, sorted[i].log_time) << i;
    EXPECT_EQ(m.channel->id, sorted[i].channel) << i;
    EXPECT_TRUE(std::equal(m.data.begin(), m.data.end(), sorted[i].data.begin(), sorted[i].data.end())) << i;
    ++i;
  });
  EXPECT_EQ(i, all.size());
  EXPECT_TRUE(r.check_summary().empty()) << r.check_summary().front();
  EXPECT_TRUE(r.problems().empty());
}

INSTANTIATE_TEST_SUITE_P(Compressions, RoundTrip, ::testing::Values(Compression::kNone, Compression::kZstd, Compression::kLz4));

TEST(McapWriter, DestroyedWithoutCloseLeavesNoFileAndEmptyFileIsValid) {
  const auto dir = temp_dir("atomic");
  {
    McapWriter w(dir / "x.mcap");
    const auto c = w.add_channel(0, "/x", "json");
    const std::uint8_t b[2] = {'{', '}'};
    w.write(c, 1, 1, b);
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  {
    McapWriter w(dir / "empty.mcap");
    w.close();
  }
  McapReader r = McapReader::open(dir / "empty.mcap");
  EXPECT_EQ(r.statistics()->message_count, 0u);
  EXPECT_EQ(r.chunk_count(), 0u);
  EXPECT_TRUE(r.check_summary().empty());
  McapWriter w(dir / "y.mcap");
  const std::uint8_t b[1] = {0};
  EXPECT_THROW(w.write(9, 0, 0, b), std::invalid_argument);
  EXPECT_THROW(w.add_channel(5, "/t", "cdr"), std::invalid_argument);
}

// in_place (a run's log): a writer that dies before close() leaves the file, holding every chunk it
// completed, each flushed whole: the lenient reader reads exactly the messages of those chunks, in
// order, and says the file was never closed. Closed, the same file is a complete, strict-valid MCAP.
TEST(McapWriter, InPlaceWithoutCloseLeavesEveryCompleteChunkReadable) {
  const auto dir = temp_dir("in_place");
  WriterOptions opt;
  opt.in_place = true;
  opt.chunk_size_bytes = 1000;
  std::vector<std::uint64_t> flushed_times;  // messages of chunks completed before the "crash"
  {
    McapWriter w(dir / "run.mcap", opt);
    const auto c = w.add_channel(0, "/x", "json");
    std::vector<std::uint8_t> data(90, 'x');
    std::vector<std::uint64_t> open_chunk;
    for (std::uint64_t i = 0; i < 35; ++i) {
      const std::uint64_t chunks_before = w.statistics().chunk_count;
      w.write(c, 100 + i, 100 + i, data);
      open_chunk.push_back(100 + i);
      if (w.statistics().chunk_count != chunks_before) {
        flushed_times.insert(flushed_times.end(), open_chunk.begin(), open_chunk.end());
        open_chunk.clear();
      }
    }
    ASSERT_GE(w.statistics().chunk_count, 3u);
    ASSERT_FALSE(open_chunk.empty());  // the test needs messages lost with the unfinished chunk
    // The chunks are in the file while the writer is still open (what a SIGKILL would leave).
    ReadOptions lenient;
    lenient.strict = false;
    McapReader r = McapReader::open(dir / "run.mcap", lenient);
    std::vector<std::uint64_t> seen;
    r.read_messages([&](const MessageView& m) { seen.push_back(m.log_time); });
    EXPECT_EQ(seen, flushed_times);
    ASSERT_FALSE(r.problems().empty());
    EXPECT_NE(r.problems().front().find("never closed"), std::string::npos) << r.problems().front();
  }  // destroyed without close(): the partial file stays
  ASSERT_TRUE(std::filesystem::exists(dir / "run.mcap"));
  EXPECT_THROW(McapReader::open(dir / "run.mcap"), McapError);
  const auto all = write_sample(dir / "closed.mcap", opt, 200);
  McapReader closed = McapReader::open(dir / "closed.mcap");
  EXPECT_EQ(closed.statistics()->message_count, all.size());
  EXPECT_TRUE(closed.check_summary().empty());
}

// The summary cross-check must notice an index that disagrees with the data: a perturbed Statistics
// count (with the summary CRC zeroed, which the format allows, so only the consistency check can see it).
TEST(McapReader, CheckSummaryCatchesAPerturbedStatisticsCount) {
  const auto dir = temp_dir("perturb");
  WriterOptions opt;
  opt.compression = Compression::kNone;
  write_sample(dir / "p.mcap", opt, 50);
  std::ifstream in(dir / "p.mcap", std::ios::binary);
  std::vector<std::uint8_t> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  McapReader good = McapReader::from_bytes(b, "p.mcap");
  ASSERT_TRUE(good.check_summary().empty());
  // Footer: summary_crc is the last 4 bytes before the closing magic.
  std::memset(b.data() + b.size() - 8 - 4, 0, 4);
  // Statistics record: find opcode 0x0B followed by its length 8 bytes, then message_count.
  const std::uint64_t summary_start = [&] {
    std::uint64_t v;
    std::memcpy(&v, b.data() + b.size() - 8 - 20, 8);
    return v;
  }();
  std::size_t at = summary_start;
  while (b[at] != 0x0B) {
    std::uint64_t len;
    std::memcpy(&len, b.data() + at + 1, 8);
    at += 9 + len;
  }
  b[at + 9] += 1;  // message_count + 1
  McapReader bad = McapReader::from_bytes(b, "p.mcap");
  const auto issues = bad.check_summary();
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_NE(issues[0].find("Statistics message_count is 51, the data has 50"), std::string::npos) << issues[0];
}

std::filesystem::path shared_bags() { return std::filesystem::path(NETPEN_SHARED_DIR) / "testdata" / "ros2bags"; }

TEST(McapReader, ReadsRealRosbag2Files) {
  if (!std::filesystem::exists(shared_bags())) GTEST_SKIP() << "no " << shared_bags() << " (shared test data absent)";
  struct Case {
    const char* file;
    std::size_t messages;
    const char* library;
  };
  for (const Case c : {Case{"talker.mcap", 20, "mcap go #(devel)"}, Case{"cdr_test_0.mcap", 7, "libmcap 0.8.0"},
                       Case{"test_bag_mcap.mcap", 188, "rosbags-0.10.10"}}) {
    SCOPED_TRACE(c.file);
    McapReader r = McapReader::open(shared_bags() / c.file);
    EXPECT_EQ(r.profile(), "ros2");
    EXPECT_EQ(r.library(), c.library);
    std::size_t n = 0, by_time = 0;
    r.read_messages([&](const MessageView&) { ++n; });
    r.read_messages_by_time([&](const MessageView&) { ++by_time; });
    EXPECT_EQ(n, c.messages);
    EXPECT_EQ(by_time, n);
    if (r.statistics()) {
      EXPECT_EQ(r.statistics()->message_count, n);
    }
    const auto issues = r.check_summary();
    EXPECT_TRUE(issues.empty()) << issues.front();
  }
}

}  // namespace
}  // namespace netpen::mcap
