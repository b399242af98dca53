#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include <csignal>

#include <sys/resource.h>

#include "netpen/io/atomic_file.hpp"
#include "netpen/io/atomic_stream.hpp"
#include "netpen/io/csv.hpp"

namespace netpen::io {
namespace {

std::filesystem::path temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("netpen_test_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

TEST(AtomicFile, WritesAndReplacesWithoutLeavingTemporaries) {
  const auto d = temp_dir("atomic");
  write_file_atomic(d / "a.txt", "first");
  write_file_atomic(d / "a.txt", "second");
  EXPECT_EQ(read_file(d / "a.txt"), "second");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(d)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

// Red-team finding (issue 19): a failed atomic write reported "Success", the error number being
// overwritten by the clean-up. A file-size limit makes the write fail with EFBIG in-process.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &old_);
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit lim = old_;
    lim.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &lim);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
};

std::string runtime_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(AtomicFile, FailedWriteReportsTheRealErrorAndLeavesNoTemporary) {
  const auto d = temp_dir("atomic_efbig");
  const std::string big(std::size_t{4} << 20, 'x');
  std::string file_msg, stream_msg;
  {
    const FileSizeLimit limit(4096);
    file_msg = runtime_error_of([&] { write_file_atomic(d / "a.txt", big); });
    stream_msg = runtime_error_of([&] {
      AtomicOutputFile out(d / "b.bin");
      out.write(big.data(), 1000);  // buffered: fails at commit's flush
      out.write(big.data(), 2000);
      out.write(big.data(), 3000);
      out.commit();
    });
  }
  EXPECT_EQ(file_msg, (d / "a.txt").string() + ": write failed: File too large");
  EXPECT_EQ(stream_msg, (d / "b.bin").string() + ": write failed: File too large");
  EXPECT_TRUE(std::filesystem::is_empty(d));
}

TEST(Csv, RoundTripAndMalformedRows) {
  const auto d = temp_dir("csv");
  {
    CsvWriter w(d / "t.csv", {"t", "x"});
    w.write_row({0.5, 1.25});
    w.write_row({1.0, -3});
    EXPECT_THROW(w.write_row({1.0}), std::invalid_argument);
  }
  const auto t = read_csv(d / "t.csv");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.column("x"), 1);
  EXPECT_DOUBLE_EQ(t.rows[1][1], -3.0);

  std::ofstream(d / "bad.csv") << "a,b\n1,2\n3,nan\n";
  try {
    read_csv(d / "bad.csv");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3: column 'b'"), std::string::npos) << e.what();
  }
}

// Crash safety: each row is in the file (handed to the OS) as soon as write_row returns, with the
// writer still open and never flushed, so a process killed at that moment leaves every complete row.
TEST(Csv, EveryRowReachesTheFileAsItIsWritten) {
  const auto d = temp_dir("csv_rows");
  CsvWriter w(d / "r.csv", {"t", "x"});
  EXPECT_EQ(read_file(d / "r.csv"), "t,x\n");
  w.write_row({0.5, 1.0});
  EXPECT_EQ(read_file(d / "r.csv"), "t,x\n0.5,1\n");
  w.write_row({1.5, 2.0});
  EXPECT_EQ(read_file(d / "r.csv"), "t,x\n0.5,1\n1.5,2\n");
}

// In place, the target is the file being written: flush() puts everything written so far in it, and
// a writer destroyed without commit() (a crash) leaves that partial file; commit() keeps it whole.
TEST(AtomicOutputFile, InPlaceFlushesIntoTheTargetAndLeavesItWhenNotCommitted) {
  const auto d = temp_dir("in_place");
  std::ofstream(d / "log.bin") << "previous run";
  {
    AtomicOutputFile out(d / "log.bin", AtomicOutputFile::Staging::kInPlace);
    EXPECT_EQ(read_file(d / "log.bin"), "");  // truncated at open: the previous run is gone
    out.write("abc", 3);
    out.flush();
    EXPECT_EQ(read_file(d / "log.bin"), "abc");
    out.write("def", 3);
  }  // destroyed without commit()
  EXPECT_EQ(read_file(d / "log.bin"), "abcdef");
  {
    AtomicOutputFile out(d / "log.bin", AtomicOutputFile::Staging::kInPlace);
    out.write("xyz", 3);
    out.commit();
  }
  EXPECT_EQ(read_file(d / "log.bin"), "xyz");
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(d)) ++entries;
  EXPECT_EQ(entries, 1u);  // no temporary beside it
}

// The writer's numbers are printf's "%.9g", character for character (logs from older netpen
// versions compare equal): random values over many magnitudes, and the special values.
TEST(Csv, NumbersAreWrittenAsPrintfPercentNineG) {
  const auto d = temp_dir("csv_format");
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-12, 12);
  std::vector<double> values{0.0, -0.0, 1.0, -1.0, 0.1, 1e-300, 123456789.0, 1234567890123.0, 0.5e-5,
                             std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::denorm_min()};
  for (int i = 0; i < 2000; ++i) values.push_back(mant(rng) * std::pow(10.0, expo(rng)));
  std::string expected = "v\n";
  {
    CsvWriter w(d / "f.csv", {"v"});
    for (const double v : values) {
      w.write_row({v});
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.9g\n", v);
      expected += buf;
    }
  }
  EXPECT_EQ(read_file(d / "f.csv"), expected);
}

}  // namespace
}  // namespace netpen::io
