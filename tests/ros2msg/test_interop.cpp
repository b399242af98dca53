// netpen's MCAP files read by an independent implementation: a file with every netpen message type
// (non-trivial values), checked by tests/interop/mcap_check.mjs with Foxglove's @mcap/core and
// @foxglove/rosmsg2-serialization (indexed and streamed; summary and indexes against the data; each
// message decoded from the file's schema text and compared with the values written here).
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "fill.hpp"
#include "netpen/mcap/writer.hpp"
#include "netpen/ros2msg/messages.hpp"

namespace netpen::ros2msg {
namespace {

const std::filesystem::path kInterop = NETPEN_INTEROP_DIR;

// Writes FILE.mcap and FILE.json; returns the number of messages.
std::size_t write_all_types(const std::filesystem::path& mcap_path, mcap::Compression compression) {
  mcap::WriterOptions opt;
  opt.compression = compression;
  opt.chunk_size_bytes = 8192;  // several chunks
  mcap::McapWriter w(mcap_path, opt);
  nlohmann::json topics = nlohmann::json::array();
  std::vector<std::uint8_t> buf;
  std::size_t count = 0, type_index = 0;
  for_each_message_type([&]<class T>() {
    const std::string topic = "/netpen/" + detail::short_type_name(T::kTypeName);
    const auto schema = w.add_schema(T::kTypeName, "ros2msg", schema_text<T>());
    const auto channel = w.add_channel(schema, topic, "cdr", {{"offered_qos_profiles", ""}});
    nlohmann::json messages = nlohmann::json::array();
    for (std::uint32_t i = 0; i < 3; ++i) {
      const T msg = test::filled<T>(1000 * i + static_cast<std::uint32_t>(type_index));
      encode(msg, buf);
      const std::uint64_t t = 1'700'000'000'000'000'000ull + i * 50'000'000ull + type_index * 1000;
      w.write(channel, t, t - 7, buf);
      messages.push_back({{"log_time", std::to_string(t)}, {"publish_time", std::to_string(t - 7)}, {"value", test::to_json(msg)}});
      ++count;
    }
    topics.push_back({{"topic", topic}, {"type", std::string(T::kTypeName)}, {"messages", messages}});
    ++type_index;
  });
  w.close();
  std::ofstream(mcap_path.string() + ".json") << nlohmann::json{{"topics", topics}}.dump();
  return count;
}

// Runs a command, returns its exit status and output.
int run(const std::string& cmd, std::string& output) {
  std::FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> b{};
  while (std::fgets(b.data(), b.size(), p)) output += b.data();
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(McapInterop, FoxgloveLibrariesReadEveryNetpenTypeWithTheRightValues) {
  std::string out;
  if (run("node --version", out) != 0) GTEST_SKIP() << "node is not installed (scripts/install-deps.sh installs it)";
  if (!std::filesystem::exists(kInterop / "node_modules" / "@mcap" / "core"))
    GTEST_SKIP() << "no " << (kInterop / "node_modules") << ": run scripts/install-deps.sh (npm ci in tests/interop)";
  const auto dir = std::filesystem::temp_directory_path() / "netpen_test_mcap_interop";
  std::filesystem::create_directories(dir);
  for (const auto compression : {mcap::Compression::kZstd, mcap::Compression::kLz4, mcap::Compression::kNone}) {
    const auto path = dir / (std::string("all_types_") + mcap::to_string(compression) + ".mcap");
    const std::size_t n = write_all_types(path, compression);
    EXPECT_EQ(n, 57u * 3);  // 57 types (ros2msg/messages.hpp: AllMessageTypes)
    std::string output;
    const int rc = run("node " + (kInterop / "mcap_check.mjs").string() + " " + path.string() + " " + path.string() + ".json", output);
    std::cout << output;
    EXPECT_EQ(rc, 0) << output;
    EXPECT_NE(output.find("mcap_check: OK"), std::string::npos);
    EXPECT_NE(output.find(std::to_string(n) + " messages"), std::string::npos);
    // Every chunk in the compression asked for ("none" = stored).
    EXPECT_NE(output.find(std::string(" chunks (") + mcap::to_string(compression) + "), "), std::string::npos) << output;
  }
}

}  // namespace
}  // namespace netpen::ros2msg
