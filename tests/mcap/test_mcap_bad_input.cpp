// The reader on damaged files: every problem is reported as "NAME: offset N: ...", strict mode throws
// McapError, lenient mode reads what it can, and nothing crashes (run under the asan preset too).
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "netpen/mcap/bytes.hpp"
#include "netpen/mcap/reader.hpp"
#include "netpen/mcap/writer.hpp"

namespace netpen::mcap {
namespace {

std::vector<std::uint8_t> sample_file(Compression compression, int messages = 60) {
  const auto dir = std::filesystem::temp_directory_path() / "netpen_test_mcap_bad";
  std::filesystem::create_directories(dir);
  const auto path = dir / (std::string(to_string(compression)) + ".mcap");
  {
    WriterOptions opt;
    opt.compression = compression;
    opt.chunk_size_bytes = 512;
    McapWriter w(path, opt);
    const auto s = w.add_schema("test/msg/A", "ros2msg", "int32 a\n");
    const auto c = w.add_channel(s, "/a", "cdr");
    std::vector<std::uint8_t> data(40);
    for (int i = 0; i < messages; ++i) {
      for (auto& b : data) b = static_cast<std::uint8_t>(i * 3 + (&b - data.data()));
      w.write(c, 100 + static_cast<std::uint64_t>(i), 100 + static_cast<std::uint64_t>(i), data);
    }
    w.close();
  }
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Outcome {
  bool threw = false;
  std::string error;
  std::size_t messages = 0;
  std::vector<std::string> problems;
};

// Opens and reads everything (file order, time order, summary check), catching McapError only: any other
// exception or a crash fails the test.
Outcome read_all(const std::vector<std::uint8_t>& bytes, bool strict) {
  Outcome o;
  ReadOptions opt;
  opt.strict = strict;
  try {
    McapReader r = McapReader::from_bytes(bytes, "bad.mcap", opt);
    r.read_messages([&](const MessageView& m) {
      ++o.messages;
      volatile std::uint8_t sink = 0;
      for (std::uint8_t b : m.data) sink = sink ^ b;  // touch every byte (ASan sees a bad span)
    });
    std::size_t by_time = 0;
    r.read_messages_by_time([&](const MessageView&) { ++by_time; });
    for (const auto& p : r.check_summary()) o.problems.push_back(p);
    for (const auto& p : r.problems()) o.problems.push_back(p);
  } catch (const McapError& e) {
    o.threw = true;
    o.error = e.what();
  }
  return o;
}

bool well_formed(const std::string& msg) { return msg.rfind("bad.mcap: offset ", 0) == 0; }

TEST(McapBadInput, TruncatedAtEveryOffset) {
  for (const Compression comp : {Compression::kNone, Compression::kZstd, Compression::kLz4}) {
    const auto full = sample_file(comp);
    ASSERT_FALSE(read_all(full, true).threw);
    std::size_t best_lenient = 0;
    for (std::size_t n = 0; n < full.size(); ++n) {
      const std::vector<std::uint8_t> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
      const Outcome strict = read_all(cut, true);
      ASSERT_TRUE(strict.threw) << "truncated at " << n;
      ASSERT_TRUE(well_formed(strict.error)) << strict.error;
      const Outcome lenient = read_all(cut, false);
      if (n >= 8 + 9 + 16) {  // magic and Header present: lenient mode reads on
        ASSERT_FALSE(lenient.threw) << n << ": " << lenient.error;
        ASSERT_FALSE(lenient.problems.empty()) << n;
        for (const auto& p : lenient.problems) ASSERT_TRUE(well_formed(p)) << p;
        ASSERT_LE(lenient.messages, 60u);
        ASSERT_GE(lenient.messages, best_lenient) << "a longer prefix must not give fewer messages";
        best_lenient = lenient.messages;
      }
    }
    // A file cut just before DataEnd still yields every message by the sequential scan.
    EXPECT_EQ(best_lenient, 60u);
  }
  const auto full = sample_file(Compression::kNone);
  const std::vector<std::uint8_t> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(full.size() - 1));
  const Outcome o = read_all(cut, true);
  EXPECT_NE(o.error.find("no Footer and closing magic"), std::string::npos) << o.error;
}

TEST(McapBadInput, FlippedBytesAreCaughtByTheCrcs) {
  const auto full = sample_file(Compression::kNone);
  // A byte in the first message's payload: the chunk's uncompressed CRC and the data section CRC both cover it.
  std::size_t payload = 0;
  for (std::size_t i = 0; i + 4 < full.size(); ++i)
    if (full[i] == 0x05 && full[i + 1] == 9 + 22 + 40 - 9) {  // Message record, content length 62
      payload = i + 9 + 22 + 5;
      break;
    }
  ASSERT_NE(payload, 0u);
  auto bad = full;
  bad[payload] ^= 0x10;
  const Outcome strict = read_all(bad, true);
  ASSERT_TRUE(strict.threw);
  EXPECT_NE(strict.error.find("data section CRC mismatch"), std::string::npos) << strict.error;
  ReadOptions lenient;
  lenient.strict = false;
  McapReader r = McapReader::from_bytes(bad, "bad.mcap", lenient);
  std::size_t n = 0;
  r.read_messages([&](const MessageView&) { ++n; });
  ASSERT_GE(r.problems().size(), 2u);
  EXPECT_NE(r.problems()[1].find("Chunk CRC mismatch"), std::string::npos) << r.problems()[1];
  EXPECT_LT(n, 60u) << "the damaged chunk is skipped";
  EXPECT_GT(n, 0u) << "the other chunks are read";

  // A byte in the summary: the summary CRC.
  auto bad2 = full;
  bad2[full.size() - 8 - 29 - 20] ^= 0x01;
  const Outcome s2 = read_all(bad2, true);
  ASSERT_TRUE(s2.threw);
  EXPECT_NE(s2.error.find("summary CRC mismatch"), std::string::npos) << s2.error;

  // zstd: a flipped byte in the compressed data is a zstd error or a chunk CRC mismatch.
  const auto z = sample_file(Compression::kZstd);
  ReadOptions strict_crcs;
  strict_crcs.strict = true;
  auto badz = z;
  badz[8 + 9 + 16 + 9 + 60 + 40] ^= 0xFF;  // inside the first chunk's records
  bool caught = false;
  try {
    McapReader rz = McapReader::from_bytes(badz, "bad.mcap", strict_crcs);
    rz.read_messages([](const MessageView&) {});
  } catch (const McapError& e) {
    caught = true;
    EXPECT_TRUE(well_formed(e.what())) << e.what();
  }
  EXPECT_TRUE(caught);

  // lz4 likewise: the lz4 decoder, the frame's content checksum or the chunk CRC catches it.
  const auto l = sample_file(Compression::kLz4);
  auto badl = l;
  badl[8 + 9 + 16 + 9 + 60 + 40] ^= 0xFF;
  bool caught_lz4 = false;
  try {
    McapReader rl = McapReader::from_bytes(badl, "bad.mcap", strict_crcs);
    rl.read_messages([](const MessageView&) {});
  } catch (const McapError& e) {
    caught_lz4 = true;
    EXPECT_TRUE(well_formed(e.what())) << e.what();
  }
  EXPECT_TRUE(caught_lz4);
}

// A hand-built file: magic, Header, Channel, one record with `opcode`, Message, DataEnd, Footer, magic.
std::vector<std::uint8_t> tiny_file(std::uint8_t opcode, const std::string& compression = "") {
  using namespace detail;
  std::vector<std::uint8_t> b(kMagic.begin(), kMagic.end());
  std::size_t at = begin_record(b, 0x01);
  put_string(b, "ros2");
  put_string(b, "test");
  finish_record(b, at);
  at = begin_record(b, 0x04);
  put<std::uint16_t>(b, 1);
  put<std::uint16_t>(b, 0);
  put_string(b, "/t");
  put_string(b, "json");
  put<std::uint32_t>(b, 0);
  finish_record(b, at);
  at = begin_record(b, opcode);
  put<std::uint32_t>(b, 0xDEADBEEF);
  finish_record(b, at);
  // A chunk holding one message, stored with the given compression name.
  std::vector<std::uint8_t> rec;
  std::size_t m = begin_record(rec, 0x05);
  put<std::uint16_t>(rec, 1);
  put<std::uint32_t>(rec, 0);
  put<std::uint64_t>(rec, 7);
  put<std::uint64_t>(rec, 7);
  put_bytes(rec, "{}", 2);
  finish_record(rec, m);
  at = begin_record(b, 0x06);
  put<std::uint64_t>(b, 7);
  put<std::uint64_t>(b, 7);
  put<std::uint64_t>(b, rec.size());
  put<std::uint32_t>(b, 0);  // no CRC
  put_string(b, compression);
  put<std::uint64_t>(b, rec.size());
  put_bytes(b, rec.data(), rec.size());
  finish_record(b, at);
  at = begin_record(b, 0x0F);
  put<std::uint32_t>(b, 0);
  finish_record(b, at);
  at = begin_record(b, 0x02);
  put<std::uint64_t>(b, 0);
  put<std::uint64_t>(b, 0);
  put<std::uint32_t>(b, 0);
  finish_record(b, at);
  put_bytes(b, kMagic.data(), kMagic.size());
  return b;
}

TEST(McapBadInput, UnknownOpcodesAndCompressions) {
  const Outcome app = read_all(tiny_file(0x80), true);  // application-defined: skipped
  EXPECT_FALSE(app.threw) << app.error;
  EXPECT_EQ(app.messages, 1u);
  const Outcome attachment_like = read_all(tiny_file(0x0C), true);  // Metadata (content ignored)
  EXPECT_FALSE(attachment_like.threw) << attachment_like.error;

  const Outcome unknown = read_all(tiny_file(0x42), true);
  ASSERT_TRUE(unknown.threw);
  EXPECT_TRUE(well_formed(unknown.error));
  EXPECT_NE(unknown.error.find("unknown record opcode 0x42"), std::string::npos) << unknown.error;
  const Outcome unknown_lenient = read_all(tiny_file(0x42), false);
  EXPECT_FALSE(unknown_lenient.threw);
  EXPECT_EQ(unknown_lenient.messages, 1u) << "the rest of the file is still read";

  // A chunk that says lz4 but holds plain records: the lz4 decoder's error, with the chunk's offset.
  const Outcome lz4 = read_all(tiny_file(0x80, "lz4"), true);
  ASSERT_TRUE(lz4.threw);
  EXPECT_TRUE(well_formed(lz4.error));
  EXPECT_NE(lz4.error.find("Chunk: "), std::string::npos) << lz4.error;
  EXPECT_NE(lz4.error.find("lz4"), std::string::npos) << lz4.error;
  const Outcome odd = read_all(tiny_file(0x80, "brotli"), false);
  ASSERT_FALSE(odd.problems.empty());
  EXPECT_NE(odd.problems.back().find("compression 'brotli' is not supported (netpen reads '', 'zstd' and 'lz4')"), std::string::npos)
      << odd.problems.back();

  std::vector<std::uint8_t> not_mcap = {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'};
  const Outcome g = read_all(not_mcap, false);
  ASSERT_TRUE(g.threw);
  EXPECT_EQ(g.error, "bad.mcap: offset 0: not an MCAP file (no MCAP magic)");
}

// Seeded mutations of valid files: flipped bytes, overwritten runs, truncations, inserted garbage.
// The reader may report anything, but only as McapError with a well-formed message.
TEST(McapBadInput, SeededMutationsNeverCrash) {
  std::mt19937 rng(20261217);
  const std::vector<std::vector<std::uint8_t>> seeds = {sample_file(Compression::kNone, 30), sample_file(Compression::kZstd, 30),
                                                        tiny_file(0x80), sample_file(Compression::kLz4, 30)};
  int detected = 0, total = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    auto b = seeds[static_cast<std::size_t>(iter) % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % b.size();
      switch (rng() % 4) {
        case 0: b[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8)); break;
        case 1:
          for (std::size_t i = at; i < std::min(b.size(), at + 8); ++i) b[i] = static_cast<std::uint8_t>(rng());
          break;
        case 2: b.resize(std::max<std::size_t>(at, 1)); break;
        case 3: b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), static_cast<std::uint8_t>(rng())); break;
      }
    }
    for (const bool strict : {true, false}) {
      const Outcome o = read_all(b, strict);
      if (o.threw) {
        ASSERT_TRUE(well_formed(o.error)) << o.error;
      }
      for (const auto& p : o.problems) ASSERT_TRUE(well_formed(p)) << p;
      if (strict) {
        ++total;
        detected += o.threw || !o.problems.empty();
      }
    }
  }
  // Nearly every mutation is detected (CRCs, structure); a few land where no check can see them
  // (for example an application record's bytes, or a mutated seed that still parses identically).
  EXPECT_GT(detected, total * 9 / 10) << detected << " of " << total;
}

}  // namespace
}  // namespace netpen::mcap
