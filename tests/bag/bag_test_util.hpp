#pragma once
// Helpers of the bag tests: the shared test data, temp folders, bunzip2 of a whole file, python3-rosbag.
#include <bzlib.h>
#include <unistd.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace netpen::bag::testing {

namespace fs = std::filesystem;

inline fs::path tagslam_dir() { return fs::path(NETPEN_SHARED_DIR) / "testdata" / "tagslam"; }
inline fs::path ros2bags_dir() { return fs::path(NETPEN_SHARED_DIR) / "testdata" / "ros2bags"; }

inline fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("netpen-bag-" + name + "-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

inline std::vector<std::uint8_t> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
inline void write_bytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// A whole .bz2 file decompressed (libbz2's stream API).
inline std::vector<std::uint8_t> bunzip2(const fs::path& p) {
  std::vector<std::uint8_t> in = read_bytes(p), out;
  bz_stream s{};
  if (BZ2_bzDecompressInit(&s, 0, 0) != BZ_OK) return {};
  s.next_in = reinterpret_cast<char*>(in.data());
  s.avail_in = static_cast<unsigned>(in.size());
  std::vector<char> buf(1 << 16);
  int rc = BZ_OK;
  while (rc == BZ_OK) {
    s.next_out = buf.data();
    s.avail_out = static_cast<unsigned>(buf.size());
    rc = BZ2_bzDecompress(&s);
    out.insert(out.end(), buf.data(), buf.data() + (buf.size() - s.avail_out));
  }
  BZ2_bzDecompressEnd(&s);
  return rc == BZ_STREAM_END ? out : std::vector<std::uint8_t>{};
}

// TagSLAM's CASE/tag_detections.bag.bz2 decompressed into `dir`; empty path if the data is absent.
inline fs::path tagslam_bag(const std::string& c, const fs::path& dir) {
  const fs::path src = tagslam_dir() / c / "tag_detections.bag.bz2";
  if (!fs::exists(src)) return {};
  const fs::path out = dir / (c + ".bag");
  if (!fs::exists(out)) write_bytes(out, bunzip2(src));
  return out;
}

inline bool have_python_rosbag() {
  return std::system("/usr/bin/python3 -c 'import rosbag' >/dev/null 2>&1") == 0;
}

// rosbag (python3-rosbag) rewrites `src` with `compression` chunks of about 16 kB.
inline bool rosbag_rewrite(const fs::path& src, const fs::path& dst, const std::string& compression) {
  const std::string cmd = "/usr/bin/python3 -c \"import rosbag\nwith rosbag.Bag('" + src.string() + "') as i, rosbag.Bag('" +
                          dst.string() + "', 'w', compression='" + compression +
                          "', chunk_threshold=16384) as o:\n for tp, raw, t, c in i.read_messages(raw=True, "
                          "return_connection_header=True): o.write(tp, raw, t, raw=True, connection_header=c)\"";
  return std::system(cmd.c_str()) == 0;
}

}  // namespace netpen::bag::testing
